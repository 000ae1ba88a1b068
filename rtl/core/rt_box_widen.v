`default_nettype none
// rt_box_widen: the conservative hit decision of one child box, pipelined.
//
// Takes a child's slab interval [tn, tf] and decides hit = !(tf*K < tn) with the widening
// constant K = 1 + 4*2^-MAN_W (1 + 2*gamma(3) rounded up; docs/arithmetic.md "Conservative
// box test"), exactly golden.box_test's last step: the exit distance goes through an fp_mul
// once more, times K, and a NaN interval end counts as a hit. The entry distance tn passes
// through unchanged (ordering and the stack use it unwidened). This module is the one place
// the widening rule lives in the pipelined box path (rt_box_pipe): a change of the rule is a
// change here and in golden.box_test.
//
// Drive: a valid/ready stream like fp_mul's (it is one, with tn and the tag riding along as
// its tag): (tn_i, tf_i, tag_i) transfers on a rising edge with in_valid_i && in_ready_o;
// (tn_o, hit_o, tag_o) appears MUL_STAGES cycles later with out_valid_o and is held until
// out_ready_i; one interval per cycle; in_ready_o depends combinationally on out_ready_i.
module rt_box_widen #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits (>= 3)
    parameter integer MUL_STAGES = 2,   // fp_mul latency
    parameter integer TAG_W      = 1    // width of the tag carried along
) (
    input  wire                 clk,
    input  wire                 rst,
    input  wire                 in_valid_i,
    output wire                 in_ready_o,
    input  wire [EXP_W+MAN_W:0] tn_i,
    input  wire [EXP_W+MAN_W:0] tf_i,
    input  wire [TAG_W-1:0]     tag_i,
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [EXP_W+MAN_W:0] tn_o,
    output wire                 hit_o,
    output wire [TAG_W-1:0]     tag_o
);
    localparam integer W = 1 + EXP_W + MAN_W;

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .MAN_MIN(3), .TAG_W(TAG_W),
               .COUNTS_OK(MUL_STAGES >= 1)) u_check ();

    // K = 1 + 4 ulp(1): 2*gamma(3) = 6u/(1-3u), u = 2^-(MAN_W+1), is strictly between 3 and 4
    // ulps of 1 for MAN_W >= 3, so rounding 1 + 2*gamma(3) up gives the fraction field 4.
    localparam [W-1:0] K_WIDEN = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {(MAN_W-3){1'b0}}, 3'b100};

    wire [W-1:0] tfk;
    fp_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES), .TAG_W(W + TAG_W)) u_mul (
        .clk(clk), .rst(rst),
        .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .a_i(tf_i), .b_i(K_WIDEN), .tag_i({tn_i, tag_i}),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i),
        .y_o(tfk), .tag_o({tn_o, tag_o})
    );

    wire miss, unused_eq, unused_unord;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp (
        .a_i(tfk), .b_i(tn_o), .lt_o(miss), .eq_o(unused_eq), .unord_o(unused_unord)
    );
    assign hit_o = !miss;
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, unused_eq, unused_unord};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
