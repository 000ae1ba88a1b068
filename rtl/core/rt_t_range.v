`default_nettype none
// verilator lint_off PINCONNECTEMPTY
// (the comparators' unordered outputs are left open: lt and eq are already false on a NaN)
// rt_t_range: the distance part of a triangle test's hit condition, combinational.
//
// ok_o = tmin <= t && t < tbest && 1/det != 0, with ordered compares (fp_cmp: a NaN fails
// both) and 1/det tested on its exponent field: a reciprocal flushed to zero (|det| beyond
// the format's range, narrow formats) makes t, u and v zero, which would pass every other
// test, so such a triangle misses (golden.tri_test and golden.tri_test_wt).
// The one place the rule lives for rt_tri and rt_tri_wt.
//
// Drive: t_i, the ray's bounds and inv_i = 1/det; no clock.
module rt_t_range #(
    parameter integer EXP_W = 8,    // float exponent bits
    parameter integer MAN_W = 23    // float fraction bits
) (
    input  wire [EXP_W+MAN_W:0] t_i,
    input  wire [EXP_W+MAN_W:0] tmin_i,
    input  wire [EXP_W+MAN_W:0] tbest_i,
    input  wire [EXP_W+MAN_W:0] inv_i,
    output wire                 ok_o
);
    localparam integer W = 1 + EXP_W + MAN_W;

    wire tmin_lt, tmin_eq, tb_lt;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_tmin (       // tmin <= t
        .a_i(tmin_i), .b_i(t_i), .lt_o(tmin_lt), .eq_o(tmin_eq), .unord_o()
    );
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_tb (         // t < tbest
        .a_i(t_i), .b_i(tbest_i), .lt_o(tb_lt), .eq_o(), .unord_o()
    );
    // verilator lint_off UNUSEDSIGNAL
    wire inv_sign_frac = &{1'b0, inv_i[W-1], inv_i[MAN_W-1:0]};   // only the exponent matters
    // verilator lint_on UNUSEDSIGNAL
    assign ok_o = (tmin_lt || tmin_eq) && tb_lt && (|inv_i[W-2:MAN_W]);
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
