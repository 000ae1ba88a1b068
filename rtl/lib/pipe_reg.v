`default_nettype none
// pipe_reg: one register stage on a valid/ready stream (a pipeline register that cuts the
// data path; ready stays combinational).
//
// Holds one word: in_ready_o = !out_valid_o || out_ready_i, so with out_ready_i high a word
// passes every cycle, one cycle late. rst (synchronous, active high) empties it; the data
// register has no reset.
//
// Drive: a valid/ready stream in (in_valid_i, in_ready_o, in_data_i), one out (out_valid_o,
// out_ready_i, out_data_o); a word moves on a rising edge with valid and ready high.
module pipe_reg #(
    parameter integer WIDTH = 8    // bits per word
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             in_valid_i,
    output wire             in_ready_o,
    input  wire [WIDTH-1:0] in_data_i,
    output wire             out_valid_o,
    input  wire             out_ready_i,
    output wire [WIDTH-1:0] out_data_o
);
    generate
        if (WIDTH < 1) begin : g_bad_width
            rtunit_param_error_pipe_reg_width u_err();
        end
    endgenerate

    reg             valid_q;
    reg [WIDTH-1:0] data_q;
    assign in_ready_o  = !valid_q || out_ready_i;
    assign out_valid_o = valid_q;
    assign out_data_o  = data_q;
    always @(posedge clk) begin
        if (rst)             valid_q <= 1'b0;
        else if (in_ready_o) valid_q <= in_valid_i;
        if (in_ready_o && in_valid_i) data_q <= in_data_i;
    end
endmodule
`default_nettype wire
