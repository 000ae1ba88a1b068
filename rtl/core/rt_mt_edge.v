`default_nettype none
// rt_mt_edge: Moller-Trumbore's edge tests with the edge tolerance, combinational.
//
// inside_o = -tau <= u && -tau <= v && u + v <= 1 + tau (ordered compares: a NaN is
// outside), tau = EDGE_TOL * 2^-MAN_W: exactly golden._tri_test's bounds (golden.mt_edge_tol).
// The barycentrics of Moller-Trumbore carry a rounding error of a few ulps of 1 times the
// ratio of the ray origin's distance to the triangle size, and it differs between the two
// triangles of a shared edge, so exact bounds (0, 1) leave rays through the edge that both
// reject; tau widens each triangle across its edges by tau of its size (docs/numerics.md).
// The one place the rule lives for rt_tri and rt_tri_pipe: a change is a change here and in
// golden.mt_edge_tol.
//
// Drive: u_i, v_i and their rounded sum s_i = u + v (the unit's own fp_add); no clock.
module rt_mt_edge #(
    parameter integer EXP_W    = 8,    // float exponent bits
    parameter integer MAN_W    = 23,   // float fraction bits
    parameter integer EDGE_TOL = 16    // tolerance in ulps of 1, a power of two below 2^MAN_W
) (
    input  wire [EXP_W+MAN_W:0] u_i,
    input  wire [EXP_W+MAN_W:0] v_i,
    input  wire [EXP_W+MAN_W:0] s_i,
    output wire                 inside_o
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ONE = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    // -tau and 1 + tau, tau = 2^(TOL_LOG2 - MAN_W)
    localparam integer TOL_LOG2 = $clog2(EDGE_TOL);
    localparam integer TOL_EXP  = (1 << (EXP_W - 1)) - 1 + TOL_LOG2 - MAN_W;
    localparam [W-1:0] NEG_TOL  = {1'b1, TOL_EXP[EXP_W-1:0], {MAN_W{1'b0}}};
    localparam [W-1:0] ONE_TOL  = {ONE[W-1:MAN_W], EDGE_TOL[MAN_W-1:0]};

    generate
        if (EDGE_TOL < 1 || (1 << TOL_LOG2) != EDGE_TOL || TOL_LOG2 >= MAN_W
            || TOL_EXP < 1) begin : g_bad_tol
            rtunit_param_error_rt_mt_edge_tol u_err();
        end
    endgenerate

    // le(a, b) = lt(a, b) || eq(a, b)
    wire u_lt, u_eq, v_lt, v_eq, s_lt, s_eq;
    wire unused_u_un, unused_v_un, unused_s_un;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_u (          // -tau <= u
        .a_i(NEG_TOL), .b_i(u_i), .lt_o(u_lt), .eq_o(u_eq), .unord_o(unused_u_un)
    );
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_v (          // -tau <= v
        .a_i(NEG_TOL), .b_i(v_i), .lt_o(v_lt), .eq_o(v_eq), .unord_o(unused_v_un)
    );
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_s (          // u + v <= 1 + tau
        .a_i(s_i), .b_i(ONE_TOL), .lt_o(s_lt), .eq_o(s_eq), .unord_o(unused_s_un)
    );
    assign inside_o = (u_lt || u_eq) && (v_lt || v_eq) && (s_lt || s_eq);
endmodule
`default_nettype wire
