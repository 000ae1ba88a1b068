`default_nettype none
// rt_fpu: the floating-point units one ray's tests share - one fp_add, one fp_mul, one fp_div.
//
// rt_box, rt_tri and rt_tri_wt own no arithmetic: each issues its operations on a packed
// client port (fpu_q_o / fpu_r_i, the three request/result port groups below packed as
// rtl/fp/rt_fpu_bus.vh lays them out), and whoever instantiates them connects it to one
// rt_fpu. rt_core shares a single rt_fpu
// between the box unit, the intersector and its own ray setup, because the traversal never
// runs a box test and a triangle test at once (see rt_core, "shared units"); a unit testbench
// connects one client directly.
//
// Drive: every group is a valid/ready request stream (operands and a tag) and a valid/ready
// result stream returning the tag unchanged, results in request order per unit. fp_add and
// fp_mul are pipelined (ADD_STAGES / MUL_STAGES cycles, one operation per cycle); fp_div is
// iterative (one operation at a time, DIV_BITS quotient bits per cycle: ceil((MAN_W + 2) /
// DIV_BITS) + 2 cycles). See fp_add.v, fp_mul.v, fp_div.v.
module rt_fpu #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits
    parameter integer ADD_STAGES = 2,   // fp_add latency (>= 1)
    parameter integer MUL_STAGES = 2,   // fp_mul latency (>= 1)
    parameter integer TAG_W      = 5,   // tag bits of add and mul operations
    parameter integer DTAG_W     = 2,   // tag bits of div operations
    parameter integer DIV_BITS   = 1    // fp_div quotient bits per cycle (1, 2)
) (
    input  wire                   clk,
    input  wire                   rst,            // synchronous, active high: drops all work
    // adder: y = a + b, or a - b when add_sub_i
    input  wire                   add_valid_i,
    output wire                   add_ready_o,
    input  wire [EXP_W+MAN_W:0]   add_a_i,
    input  wire [EXP_W+MAN_W:0]   add_b_i,
    input  wire                   add_sub_i,
    input  wire [TAG_W-1:0]       add_tag_i,
    output wire                   add_res_valid_o,
    input  wire                   add_res_ready_i,
    output wire [EXP_W+MAN_W:0]   add_res_o,
    output wire [TAG_W-1:0]       add_res_tag_o,
    // multiplier: y = a * b
    input  wire                   mul_valid_i,
    output wire                   mul_ready_o,
    input  wire [EXP_W+MAN_W:0]   mul_a_i,
    input  wire [EXP_W+MAN_W:0]   mul_b_i,
    input  wire [TAG_W-1:0]       mul_tag_i,
    output wire                   mul_res_valid_o,
    input  wire                   mul_res_ready_i,
    output wire [EXP_W+MAN_W:0]   mul_res_o,
    output wire [TAG_W-1:0]       mul_res_tag_o,
    // divider: y = a / b
    input  wire                   div_valid_i,
    output wire                   div_ready_o,
    input  wire [EXP_W+MAN_W:0]   div_a_i,
    input  wire [EXP_W+MAN_W:0]   div_b_i,
    input  wire [DTAG_W-1:0]      div_tag_i,
    output wire                   div_res_valid_o,
    input  wire                   div_res_ready_i,
    output wire [EXP_W+MAN_W:0]   div_res_o,
    output wire [DTAG_W-1:0]      div_res_tag_o
);
    generate
        if (TAG_W < 1 || DTAG_W < 1) begin : g_bad_tag
            rtunit_param_error_rt_fpu_tag_width u_err();
        end
    endgenerate

    fp_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES), .TAG_W(TAG_W)) u_add (
        .clk(clk), .rst(rst),
        .in_valid_i(add_valid_i), .in_ready_o(add_ready_o),
        .a_i(add_a_i), .b_i(add_b_i), .sub_i(add_sub_i), .tag_i(add_tag_i),
        .out_valid_o(add_res_valid_o), .out_ready_i(add_res_ready_i),
        .y_o(add_res_o), .tag_o(add_res_tag_o)
    );
    fp_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES), .TAG_W(TAG_W)) u_mul (
        .clk(clk), .rst(rst),
        .in_valid_i(mul_valid_i), .in_ready_o(mul_ready_o),
        .a_i(mul_a_i), .b_i(mul_b_i), .tag_i(mul_tag_i),
        .out_valid_o(mul_res_valid_o), .out_ready_i(mul_res_ready_i),
        .y_o(mul_res_o), .tag_o(mul_res_tag_o)
    );
    fp_div #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(DTAG_W), .BITS(DIV_BITS)) u_div (
        .clk(clk), .rst(rst),
        .in_valid_i(div_valid_i), .in_ready_o(div_ready_o),
        .a_i(div_a_i), .b_i(div_b_i), .tag_i(div_tag_i),
        .out_valid_o(div_res_valid_o), .out_ready_i(div_res_ready_i),
        .y_o(div_res_o), .tag_o(div_res_tag_o)
    );
endmodule
`default_nettype wire
