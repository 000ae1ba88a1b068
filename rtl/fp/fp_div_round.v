`default_nettype none
// fp_div_round: the rounding step of a restoring floating-point divider, combinational
// (fp_div's last cycle; the same arithmetic as fp_div_pipe's last stage, which can use it).
//
// The quotient of a CLS_NUM division (fp_div_dec) is {1, q_i} = {1, fraction[MAN_W], round,
// last} with the biased exponent e_i of its leading 1, and the final remainder rem_i, whose
// non-zero-ness is the sticky bit. Rounds to nearest even by one increment of {exponent,
// fraction}, then a biased exponent >= 2^EXP_W-1 gives infinity and <= 0 gives zero (FTZ
// after rounding), with sign s_i (docs/arithmetic.md; softfloat.FloatFormat.div).
//
// Drive: q_i, rem_i, e_i, s_i; no clock. EXP_W and MAN_W as fp_div_dec.
module fp_div_round #(
    parameter integer EXP_W = 8,    // exponent field width
    parameter integer MAN_W = 23    // fraction field width, hidden bit not counted
) (
    input  wire [MAN_W+1:0]     q_i,     // quotient bits after the leading 1
    input  wire [MAN_W+2:0]     rem_i,   // final partial remainder
    input  wire [EXP_W+1:0]     e_i,     // biased exponent of the leading 1 (signed)
    input  wire                 s_i,     // sign
    output wire [EXP_W+MAN_W:0] y_o
);
    localparam integer W  = 1 + EXP_W + MAN_W;
    localparam integer XW = EXP_W + 2;
    localparam [EXP_W-1:0] EMAX = {EXP_W{1'b1}};

    wire                rb    = q_i[1];
    wire                st    = q_i[0] | (|rem_i);
    wire                up    = rb & (st | q_i[2]);
    wire [XW+MAN_W-1:0] rnd   = {e_i, q_i[MAN_W+1:2]} + {{(XW+MAN_W-1){1'b0}}, up};
    wire [XW-1:0]       e_fin = rnd[XW+MAN_W-1:MAN_W];
    wire                ovf   = $signed(e_fin) >= $signed({2'b00, EMAX});
    wire                unf   = e_fin[XW-1] | (e_fin == {XW{1'b0}});

    assign y_o = ovf ? {s_i, EMAX, {MAN_W{1'b0}}} :
                 unf ? {s_i, {(W-1){1'b0}}} :
                       {s_i, e_fin[EXP_W-1:0], rnd[MAN_W-1:0]};
endmodule
`default_nettype wire
