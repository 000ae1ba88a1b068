`default_nettype none
// fp_lanes: LANES floating-point adders or multipliers side by side, moving in lockstep.
//
// One valid/ready stream of LANES operations (a_i[W*k +: W] op b_i[W*k +: W] in lane k) plus
// SIDE_W bits of side data that ride along unchanged (the values a pipelined datapath needs
// further down). OP = 0: fp_add (sub_i[k] = 1: a - b), OP = 1: fp_mul (sub_i ignored).
// All lanes take the same valid and the same ready, so their pipeline state is identical and
// lane 0's handshake speaks for all of them; lane 0 also carries the side data as its tag.
// Arithmetic, latency and stall behaviour are exactly those of fp_add / fp_mul with
// STAGES: results appear STAGES cycles after the operation transfers, in order; in_ready_o
// depends combinationally on out_ready_i; one operation group per cycle.
module fp_lanes #(
    parameter integer OP     = 0,    // 0: fp_add, 1: fp_mul
    parameter integer LANES  = 1,    // operations per group (>= 1)
    parameter integer EXP_W  = 8,    // exponent field width
    parameter integer MAN_W  = 23,   // fraction field width
    parameter integer STAGES = 2,    // pipeline registers = latency (>= 1)
    parameter integer SIDE_W = 1     // side-data bits (>= 1)
) (
    input  wire                             clk,
    input  wire                             rst,
    input  wire                             in_valid_i,
    output wire                             in_ready_o,
    input  wire [LANES*(EXP_W+MAN_W+1)-1:0] a_i,
    input  wire [LANES*(EXP_W+MAN_W+1)-1:0] b_i,
    input  wire [LANES-1:0]                 sub_i,
    input  wire [SIDE_W-1:0]                side_i,
    output wire                             out_valid_o,
    input  wire                             out_ready_i,
    output wire [LANES*(EXP_W+MAN_W+1)-1:0] y_o,
    output wire [SIDE_W-1:0]                side_o
);
    localparam integer W = 1 + EXP_W + MAN_W;

    generate
        if (OP != 0 && OP != 1) begin : g_bad_op
            rtunit_param_error_fp_lanes_op u_err();
        end
        if (LANES < 1) begin : g_bad_lanes
            rtunit_param_error_fp_lanes_lanes u_err();
        end
        if (SIDE_W < 1) begin : g_bad_side
            rtunit_param_error_fp_lanes_side_w u_err();
        end
    endgenerate

    wire [LANES-1:0] rdy, vld;
    genvar k;
    generate
        for (k = 0; k < LANES; k = k + 1) begin : g_lane
            localparam integer TW = (k == 0) ? SIDE_W : 1;
            wire [TW-1:0] tag_in, tag_out;
            if (k == 0) begin : g_lead
                assign tag_in = side_i;
                assign side_o = tag_out;
            end else begin : g_follow
                assign tag_in = 1'b0;
                // verilator lint_off UNUSEDSIGNAL
                wire unused_tag = tag_out[0];
                // verilator lint_on UNUSEDSIGNAL
            end
            if (OP == 0) begin : g_add
                fp_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(STAGES), .TAG_W(TW)) u_op (
                    .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(rdy[k]),
                    .a_i(a_i[W*k +: W]), .b_i(b_i[W*k +: W]), .sub_i(sub_i[k]), .tag_i(tag_in),
                    .out_valid_o(vld[k]), .out_ready_i(out_ready_i),
                    .y_o(y_o[W*k +: W]), .tag_o(tag_out)
                );
            end else begin : g_mul
                fp_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(STAGES), .TAG_W(TW)) u_op (
                    .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(rdy[k]),
                    .a_i(a_i[W*k +: W]), .b_i(b_i[W*k +: W]), .tag_i(tag_in),
                    .out_valid_o(vld[k]), .out_ready_i(out_ready_i),
                    .y_o(y_o[W*k +: W]), .tag_o(tag_out)
                );
            end
        end
    endgenerate
    assign in_ready_o  = rdy[0];
    assign out_valid_o = vld[0];
    // lanes 1.. move in lockstep with lane 0; their handshakes and (fp_mul) sub_i are unused
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, rdy, vld, sub_i};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
