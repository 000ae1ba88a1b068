// Port declarations of an rt_fpu client's adder and multiplier groups (rt_box, rt_tri,
// rt_tri_wt include this in their port lists; the mirror image of rt_fpu's add_* / mul_*):
// request valid/ready with operands a, b (and sub for the adder) and a 5-bit tag, result
// valid/ready with the value and the tag returned. Needs EXP_W and MAN_W.
output wire                   add_valid_o,
input  wire                   add_ready_i,
output wire [EXP_W+MAN_W:0]   add_a_o,
output wire [EXP_W+MAN_W:0]   add_b_o,
output wire                   add_sub_o,
output wire [4:0]             add_tag_o,
input  wire                   add_res_valid_i,
output wire                   add_res_ready_o,
input  wire [EXP_W+MAN_W:0]   add_res_i,
input  wire [4:0]             add_res_tag_i,
output wire                   mul_valid_o,
input  wire                   mul_ready_i,
output wire [EXP_W+MAN_W:0]   mul_a_o,
output wire [EXP_W+MAN_W:0]   mul_b_o,
output wire [4:0]             mul_tag_o,
input  wire                   mul_res_valid_i,
output wire                   mul_res_ready_o,
input  wire [EXP_W+MAN_W:0]   mul_res_i,
input  wire [4:0]             mul_res_tag_i
