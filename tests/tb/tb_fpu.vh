// Included by the unit testbenches (tb_rt_unit.v, tb_rt_isect.v): the f_* wires and the one
// rt_fpu the unit under test issues its arithmetic to (EXP_W, MAN_W, ADD_STAGES, MUL_STAGES
// and W come from the including testbench).
    wire         f_add_valid, f_add_ready, f_add_sub, f_add_rvalid, f_add_rready;
    wire [W-1:0] f_add_a, f_add_b, f_add_y;
    wire [4:0]   f_add_tag, f_add_rtag;
    wire         f_mul_valid, f_mul_ready, f_mul_rvalid, f_mul_rready;
    wire [W-1:0] f_mul_a, f_mul_b, f_mul_y;
    wire [4:0]   f_mul_tag, f_mul_rtag;
    wire         f_div_valid, f_div_ready, f_div_rvalid, f_div_rready;
    wire [W-1:0] f_div_a, f_div_b, f_div_y;
    wire         f_div_tag;
    wire [1:0]   f_div_rtag;
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
             .TAG_W(5), .DTAG_W(2)) u_fpu (
        .clk(clk), .rst(rst),
        .add_valid_i(f_add_valid), .add_ready_o(f_add_ready), .add_a_i(f_add_a),
        .add_b_i(f_add_b), .add_sub_i(f_add_sub), .add_tag_i(f_add_tag),
        .add_res_valid_o(f_add_rvalid), .add_res_ready_i(f_add_rready),
        .add_res_o(f_add_y), .add_res_tag_o(f_add_rtag),
        .mul_valid_i(f_mul_valid), .mul_ready_o(f_mul_ready), .mul_a_i(f_mul_a),
        .mul_b_i(f_mul_b), .mul_tag_i(f_mul_tag),
        .mul_res_valid_o(f_mul_rvalid), .mul_res_ready_i(f_mul_rready),
        .mul_res_o(f_mul_y), .mul_res_tag_o(f_mul_rtag),
        .div_valid_i(f_div_valid), .div_ready_o(f_div_ready), .div_a_i(f_div_a),
        .div_b_i(f_div_b), .div_tag_i({1'b0, f_div_tag}),
        .div_res_valid_o(f_div_rvalid), .div_res_ready_i(f_div_rready),
        .div_res_o(f_div_y), .div_res_tag_o(f_div_rtag)
    );
