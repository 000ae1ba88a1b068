`default_nettype none
// fp_cmp - combinational floating-point comparator: lt_o = (a < b), eq_o = (a == b).
//
// Semantics (docs/arithmetic.md; host/rtunit/model/softfloat.py FloatFormat.lt/eq): IEEE ordered
// comparisons with denormals-are-zero, so -0, +0 and every subnormal compare equal; if either
// input is a NaN both lt_o and eq_o are 0 and unord_o is 1. a <= b is lt_o | eq_o.
//
// Driving it: purely combinational, no clock. Each operand is mapped to an order-preserving
// signed key (magnitude, negated for negative values, zero for zero/subnormal) and the keys
// are compared; synthesis turns this into two magnitude comparators and a little logic.
module fp_cmp #(
    parameter integer EXP_W = 8,   // exponent field width (3..15)
    parameter integer MAN_W = 23   // fraction field width, hidden bit not counted (2..52)
) (
    input  wire [EXP_W+MAN_W:0] a_i,      // sign | exponent | fraction
    input  wire [EXP_W+MAN_W:0] b_i,
    output wire                 lt_o,     // a < b (ordered)
    output wire                 eq_o,     // a == b (ordered)
    output wire                 unord_o   // a or b is a NaN
);
    localparam integer W  = 1 + EXP_W + MAN_W;
    localparam integer MW = EXP_W + MAN_W;          // magnitude width

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_check ();

    wire            sa = a_i[W-1];
    wire            sb = b_i[W-1];
    wire [MW-1:0]   ma = a_i[MW-1:0];
    wire [MW-1:0]   mb = b_i[MW-1:0];
    wire            za = (a_i[MW-1:MAN_W] == {EXP_W{1'b0}});       // zero or subnormal
    wire            zb = (b_i[MW-1:MAN_W] == {EXP_W{1'b0}});
    wire            na = (a_i[MW-1:MAN_W] == {EXP_W{1'b1}}) && (a_i[MAN_W-1:0] != 0);
    wire            nb = (b_i[MW-1:MAN_W] == {EXP_W{1'b1}}) && (b_i[MAN_W-1:0] != 0);

    // Effective sign: zeros count as positive so that -0 == +0.
    wire            ea = sa && !za;
    wire            eb = sb && !zb;
    // |a| < |b| and |a| == |b| with zeros (and subnormals) read as 0, without masking the
    // magnitudes: a zero side decides on its own (a nonzero exponent means a magnitude > 0),
    // so the raw comparison is needed only when neither side is zero.
    wire            raw_lt = (ma < mb);
    wire            raw_eq = (ma == mb);
    wire            mag_lt = za ? !zb : (!zb && raw_lt);
    wire            mag_eq = za ? zb  : (!zb && raw_eq);

    // a < b: a negative and b not; or both positive and |a| < |b|; or both negative and
    // |a| > |b|.
    wire lt_raw = (ea && !eb) ? 1'b1 :
                  (!ea && eb) ? 1'b0 :
                  ea          ? (!mag_lt && !mag_eq) : mag_lt;
    wire eq_raw = (ea == eb) && mag_eq;

    assign unord_o = na || nb;
    assign lt_o    = lt_raw && !unord_o;
    assign eq_o    = eq_raw && !unord_o;
endmodule

`default_nettype wire
