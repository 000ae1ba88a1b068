// Included in an intersector's port connections: its divider ports to tb_fpu.vh's wires.
.div_valid_o(f_div_valid), .div_ready_i(f_div_ready), .div_a_o(f_div_a),
.div_b_o(f_div_b), .div_tag_o(f_div_tag),
.div_res_valid_i(f_div_rvalid), .div_res_ready_o(f_div_rready),
.div_res_i(f_div_y), .div_res_tag_i(f_div_rtag[0])
