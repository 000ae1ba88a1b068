// Included in a unit's port connections: its adder and multiplier ports to tb_fpu.vh's wires.
.add_valid_o(f_add_valid), .add_ready_i(f_add_ready), .add_a_o(f_add_a),
.add_b_o(f_add_b), .add_sub_o(f_add_sub), .add_tag_o(f_add_tag),
.add_res_valid_i(f_add_rvalid), .add_res_ready_o(f_add_rready),
.add_res_i(f_add_y), .add_res_tag_i(f_add_rtag),
.mul_valid_o(f_mul_valid), .mul_ready_i(f_mul_ready), .mul_a_o(f_mul_a),
.mul_b_o(f_mul_b), .mul_tag_o(f_mul_tag),
.mul_res_valid_i(f_mul_rvalid), .mul_res_ready_o(f_mul_rready),
.mul_res_i(f_mul_y), .mul_res_tag_i(f_mul_rtag)
