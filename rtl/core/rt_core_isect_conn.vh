// Included by rt_core in the port connections of its intersector (rt_tri or rt_tri_wt, one
// generate branch each): everything but clk/rst, ray_start_i and the parameters. The ray,
// the triangle word stream and the result, and the client side of the shared rt_fpu (the
// adder and multiplier only while rt_box does not own them, the divider through rt_core's
// arbiter).
.o_x_i(o_q[0]), .o_y_i(o_q[1]), .o_z_i(o_q[2]),
.d_x_i(d_q[0]), .d_y_i(d_q[1]), .d_z_i(d_q[2]),
.tmin_i(tmin_q), .tbest_i(tbest_q),
.word_valid_i(tri_word_valid), .word_ready_o(tri_word_ready),
.word_i(tri_resp_data_i[W-1:0]),
.res_valid_o(tri_res_valid), .res_ready_i(state_q == S_TRI_WAIT),
.res_hit_o(tri_res_hit), .res_t_o(tri_t), .res_u_o(tri_u), .res_v_o(tri_v),
.add_valid_o(tr_add_valid), .add_ready_i(u_add_ready && !box_owns),
.add_a_o(tr_add_a), .add_b_o(tr_add_b), .add_sub_o(tr_add_sub),
.add_tag_o(tr_add_tag),
.add_res_valid_i(u_add_rvalid && !box_owns), .add_res_ready_o(tr_add_rready),
.add_res_i(u_add_y), .add_res_tag_i(u_add_rtag),
.mul_valid_o(tr_mul_valid), .mul_ready_i(u_mul_ready && !box_owns),
.mul_a_o(tr_mul_a), .mul_b_o(tr_mul_b), .mul_tag_o(tr_mul_tag),
.mul_res_valid_i(u_mul_rvalid && !box_owns), .mul_res_ready_o(tr_mul_rready),
.mul_res_i(u_mul_y), .mul_res_tag_i(u_mul_rtag),
.div_valid_o(tr_div_valid), .div_ready_i(tr_div_ready),
.div_a_o(tr_div_a), .div_b_o(tr_div_b), .div_tag_o(tr_div_tag),
.div_res_valid_i(tr_div_rvalid), .div_res_ready_o(tr_div_rready),
.div_res_i(div_y), .div_res_tag_i(div_rtag[0])
