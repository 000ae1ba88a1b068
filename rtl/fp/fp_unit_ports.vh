// fp_unit_ports.vh: the port list of a pipelined float unit, one definition for fp_mul,
// fp_div_pipe and fp_add (which adds sub_i after it); fp_div, the iterative divider, has the
// same ports. The module declares EXP_W, MAN_W and TAG_W as parameters and includes this file
// as its ANSI port list (`module fp_x #(...) (` include `);`).
//
// An operation (a_i, b_i, tag_i) transfers on a rising edge with in_valid_i && in_ready_o;
// its result leaves on y_o / tag_o with out_valid_o, taken with out_ready_i, results in
// order; tag_i comes back unchanged. rst is synchronous, active high, and empties the unit.
    input  wire                 clk,
    input  wire                 rst,
    // operation stream in
    input  wire                 in_valid_i,
    output wire                 in_ready_o,
    input  wire [EXP_W+MAN_W:0] a_i,          // sign | exponent | fraction (divider: dividend)
    input  wire [EXP_W+MAN_W:0] b_i,          // (divider: divisor)
    input  wire [TAG_W-1:0]     tag_i,        // returned unchanged with the result
    // result stream out
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [EXP_W+MAN_W:0] y_o,
    output wire [TAG_W-1:0]     tag_o
