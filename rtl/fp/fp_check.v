`default_nettype none
// fp_check: the parameter checks every float unit shares, at elaboration.
//
// A unit instantiates it once (`fp_check #(...) u_check ();`) with its float format and, where
// it has them, its tag width and whether every stage, row, lane and fold count it takes is
// at least 1 (COUNTS_OK). A bad value instantiates a non-existent module
// rtunit_param_error_<what>() (docs/architecture.md "Conventions"), which stops Yosys and
// the Verilator build; Yosys names the unit's instance in its message. The format's range is the
// unit's: 3..15 exponent and 2..52 fraction bits by default (what fp_add, fp_mul and fp_div
// implement), narrower where a unit needs it (rt_box's widening constants: MAN_W >= 3; the
// cores: what the protocol's 32-bit words hold).
//
// Drive: parameters only; no ports.
module fp_check #(
    parameter integer EXP_W     = 8,    // exponent field width
    parameter integer MAN_W     = 23,   // fraction field width
    parameter integer EXP_MIN   = 3,    // the unit's range of EXP_W
    parameter integer EXP_MAX   = 15,
    parameter integer MAN_MIN   = 2,    // the unit's range of MAN_W
    parameter integer MAN_MAX   = 52,
    parameter integer TAG_W     = 1,    // width of the tag or side data carried along (>= 1)
    parameter [0:0]   COUNTS_OK = 1'b1  // 1: every stage / row / lane / fold count is >= 1
) ();
    generate
        if (EXP_W < EXP_MIN || EXP_W > EXP_MAX) begin : g_bad_exp
            rtunit_param_error_fp_exp_w u_err();
        end
        if (MAN_W < MAN_MIN || MAN_W > MAN_MAX) begin : g_bad_man
            rtunit_param_error_fp_man_w u_err();
        end
        if (TAG_W < 1) begin : g_bad_tag
            rtunit_param_error_fp_tag_w u_err();
        end
        if (!COUNTS_OK) begin : g_bad_counts
            rtunit_param_error_fp_stage_count u_err();
        end
    endgenerate
endmodule
`default_nettype wire
