`default_nettype none
// pipe_ctrl: the valid/enable control of a STAGES-deep pipeline whose bubbles collapse.
//
// The datapath owns its stage registers and loads stage k when en_o[k] is high; this module
// keeps which stages hold an operation. Stage 0 takes the input (in_valid_i && in_ready_o),
// stage k > 0 takes stage k-1, and the last stage is the output (out_valid_o, taken with
// out_ready_i). A stage may load when it is empty or when every stage after it can move:
// en_o[k] = out_ready_i | ~&valid[STAGES-1:k]. So in_ready_o = out_ready_i || some stage is
// empty (combinational in out_ready_i), and with out_ready_i high one operation enters and
// one leaves per cycle, STAGES cycles apart. rst (synchronous, active high) empties it.
module pipe_ctrl #(
    parameter integer STAGES = 2   // pipeline depth (>= 1)
) (
    input  wire              clk,
    input  wire              rst,
    input  wire              in_valid_i,
    output wire              in_ready_o,
    output wire              out_valid_o,
    input  wire              out_ready_i,
    output wire [STAGES-1:0] en_o        // stage k loads on this cycle's edge
);
    generate
        if (STAGES < 1) begin : g_bad_stages
            rtunit_param_error_pipe_ctrl_stages u_err();
        end
    endgenerate

    reg  [STAGES-1:0] vld_q;
    wire [STAGES-1:0] vld_in;
    genvar k;
    generate
        for (k = 0; k < STAGES; k = k + 1) begin : g_en
            assign en_o[k] = out_ready_i | ~(&vld_q[STAGES-1:k]);
            if (k == 0) begin : g_first
                assign vld_in[k] = in_valid_i;
            end else begin : g_next
                assign vld_in[k] = vld_q[k-1];
            end
        end
    endgenerate

    always @(posedge clk) begin
        if (rst) begin
            vld_q <= {STAGES{1'b0}};
        end else begin
            vld_q <= (vld_q & ~en_o) | (vld_in & en_o);
        end
    end

    assign in_ready_o  = en_o[0];
    assign out_valid_o = vld_q[STAGES-1];
endmodule
`default_nettype wire
