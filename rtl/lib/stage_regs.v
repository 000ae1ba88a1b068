`default_nettype none
// stage_regs: the data registers of N consecutive pipeline stages, or a wire (N = 0).
//
// Register j (0 first) loads register j-1's word (j = 0: d_i) on a rising edge with en_i[j]
// high; q_o is the last register, or d_i itself when N = 0. The valid bits and the enables
// are pipe_ctrl's: a datapath stage that may or may not be registered (fp_add's alignment and
// normalization, fp_mul's product) and a unit's output register with its extra delay stages
// (fp_add, fp_mul, fp_div_pipe) are one instance each. No reset: the valid bits qualify the
// data.
//
// Drive: en_i from pipe_ctrl's en_o (the stages this chain holds), d_i the word entering.
module stage_regs #(
    parameter integer WIDTH = 8,   // bits per word (>= 1)
    parameter integer N     = 1    // registers in the chain (0: a wire)
) (
    input  wire                          clk,
    input  wire [((N > 0) ? N : 1)-1:0]  en_i,   // register j loads (unused when N = 0)
    input  wire [WIDTH-1:0]              d_i,
    output wire [WIDTH-1:0]              q_o
);
    generate
        if (WIDTH < 1 || N < 0) begin : g_bad
            rtunit_param_error_stage_regs_size u_err();
        end
        if (N == 0) begin : g_wire
            assign q_o = d_i;
            // verilator lint_off UNUSEDSIGNAL
            wire unused_en = &{1'b0, en_i[0], clk};
            // verilator lint_on UNUSEDSIGNAL
        end else begin : g_regs
            reg  [N*WIDTH-1:0]     q_q;
            wire [(N+1)*WIDTH-1:0] chain = {q_q, d_i};
            integer j;
            always @(posedge clk) begin
                for (j = 0; j < N; j = j + 1) begin
                    if (en_i[j]) q_q[j*WIDTH +: WIDTH] <= chain[j*WIDTH +: WIDTH];
                end
            end
            assign q_o = q_q[(N-1)*WIDTH +: WIDTH];
        end
    endgenerate
endmodule
`default_nettype wire
