// Port declarations of an rt_fpu client's divider group (rt_tri, rt_tri_wt include this in
// their port lists): request valid/ready with a / b and a 1-bit tag, result valid/ready with
// the quotient and the tag returned. Needs EXP_W and MAN_W.
output wire                   div_valid_o,
input  wire                   div_ready_i,
output wire [EXP_W+MAN_W:0]   div_a_o,
output wire [EXP_W+MAN_W:0]   div_b_o,
output wire                   div_tag_o,
input  wire                   div_res_valid_i,
output wire                   div_res_ready_o,
input  wire [EXP_W+MAN_W:0]   div_res_i,
input  wire                   div_res_tag_i
