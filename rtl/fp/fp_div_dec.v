`default_nettype none
// fp_div_dec: the decode step of a restoring floating-point divider y = a / b, combinational
// (fp_div's acceptance; the same arithmetic as fp_div_pipe's decode stage, which can use it).
//
// Classifies the operands (DAZ: a zero exponent field reads as signed zero): cls_o =
// CLS_NAN for a NaN operand, 0/0 or inf/inf; else CLS_INF for x/0 or inf/x; else CLS_ZERO
// for 0/x or x/inf; else CLS_NUM, and spec_o is the result of the first three (canonical
// NaN, or inf / zero with the xor sign s_o). For CLS_NUM it normalizes the dividend
// (r0 = ma if ma >= mb, else 2*ma, so that r0/mb lies in [1, 2): the leading quotient bit is
// 1) and returns r1_o = r0 - mb in [0, mb), the divisor significand mb_o and e_o, the biased
// exponent of the quotient's leading bit (signed, EXP_W+2 bits: ea - eb + bias, minus 1 if
// ma < mb). The division proper starts from r = 2*r1_o (fp_div_round rounds its result).
//
// Drive: a_i, b_i; no clock. EXP_W 3..15 and MAN_W 2..52 as the divider that uses it checks.
module fp_div_dec #(
    parameter integer EXP_W = 8,    // exponent field width
    parameter integer MAN_W = 23    // fraction field width, hidden bit not counted
) (
    input  wire [EXP_W+MAN_W:0] a_i,     // dividend: sign | exponent | fraction
    input  wire [EXP_W+MAN_W:0] b_i,     // divisor
    output wire [1:0]           cls_o,   // CLS_NUM 0, CLS_ZERO 1, CLS_INF 2, CLS_NAN 3
    output wire [EXP_W+MAN_W:0] spec_o,  // the result unless cls_o is CLS_NUM
    output wire                 s_o,     // result sign
    output wire [MAN_W:0]       mb_o,    // divisor significand, hidden bit set
    output wire [MAN_W:0]       r1_o,    // r0 - mb, in [0, mb)
    output wire [EXP_W+1:0]     e_o      // biased exponent of the quotient's leading bit
);
    localparam integer W  = 1 + EXP_W + MAN_W;
    localparam integer P  = MAN_W + 1;                  // significand bits
    localparam integer XW = EXP_W + 2;                  // signed exponent width
    localparam [EXP_W-1:0] EMAX = {EXP_W{1'b1}};
    // bias - 1: the exponent of r0/mb in [1, 2) is ea - eb + bias, minus 1 if ma < mb.
    localparam [XW-1:0]    BIAS_M1 = {3'b000, {(EXP_W-2){1'b1}}, 1'b0};
    localparam [1:0] CLS_NUM = 2'd0, CLS_ZERO = 2'd1, CLS_INF = 2'd2, CLS_NAN = 2'd3;

    wire [EXP_W-1:0] ea = a_i[W-2:MAN_W];
    wire [EXP_W-1:0] eb = b_i[W-2:MAN_W];
    wire             za = ~(|ea);                                   // zero or subnormal
    wire             zb = ~(|eb);
    wire             ta = &ea;                                      // inf or NaN
    wire             tb = &eb;
    wire             na = ta & (|a_i[MAN_W-1:0]);
    wire             nb = tb & (|b_i[MAN_W-1:0]);
    assign s_o   = a_i[W-1] ^ b_i[W-1];
    assign cls_o = (na | nb | (za & zb) | (ta & tb)) ? CLS_NAN :
                   (ta | zb)                          ? CLS_INF :   // x/0, inf/x
                   (za | tb)                          ? CLS_ZERO :  // 0/x, x/inf
                                                        CLS_NUM;
    assign spec_o = (cls_o == CLS_NAN) ? {1'b0, EMAX, 1'b1, {(MAN_W-1){1'b0}}} :
                    (cls_o == CLS_INF) ? {s_o, EMAX, {MAN_W{1'b0}}} :
                                         {s_o, {(W-1){1'b0}}};

    wire [P-1:0]     ma = {1'b1, a_i[MAN_W-1:0]};
    wire [P-1:0]     mb = {1'b1, b_i[MAN_W-1:0]};
    // ma - mb (borrow in the top bit) and 2*ma - mb; the borrow tells which one is r0 - mb.
    // 2*ma - mb is only used when ma < mb, where it lies in (0, mb), so P bits hold it.
    wire [P:0]       d1 = {1'b0, ma} - {1'b0, mb};
    wire [P-1:0]     d2 = {ma[P-2:0], 1'b0} - mb;
    wire             hi = ~d1[P];                                   // ma >= mb
    assign mb_o = mb;
    assign r1_o = hi ? d1[P-1:0] : d2;
    assign e_o  = {2'b00, ea} - {2'b00, eb} + BIAS_M1 + {{(XW-1){1'b0}}, hi};
endmodule
`default_nettype wire
