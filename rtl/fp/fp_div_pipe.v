`default_nettype none
// fp_div_pipe - pipelined floating-point divider: y = a / b, one division per cycle.
//
// Arithmetic: bit for bit that of fp_div (docs/arithmetic.md; host/rtunit/model/softfloat.py
// FloatFormat.div): DAZ inputs, the exact quotient rounded to MAN_W+1 significant bits
// round-to-nearest-even with an unbounded exponent, then overflow -> inf and biased
// exponent <= 0 -> zero (FTZ after rounding); xor sign; x/0 = inf, x/inf = 0; NaN inputs,
// 0/0 and inf/inf give the canonical NaN.
//
// Datapath: fp_div's restoring division unrolled into an array, on fp_div's decode and
// rounding steps (fp_div_dec, fp_div_round). The decode stage normalizes
// the dividend (r0 = ma or 2*ma so that r0/mb is in [1, 2): the leading quotient bit is 1)
// and registers r = 2*(r0 - mb); then MAN_W+2 restoring rows (compare r with mb, append the
// quotient bit, subtract if it was 1, double r), ROWS rows per pipeline stage; the last
// stage rounds to nearest even (round bit, sticky = last bit | remainder != 0) with one
// increment of {exponent, fraction} and selects the special results the decode stage
// classified. Latency STAGES = ceil((MAN_W+2)/ROWS) + 2 cycles.
//
// Driving it: exactly as fp_add/fp_mul. An operation (a_i, b_i, tag_i) transfers on a rising
// edge with in_valid_i && in_ready_o; its result appears on y_o/tag_o with out_valid_o
// STAGES cycles later if out_ready_i was high; results leave in order; every stage holds
// while its successor is full and stalled (bubbles collapse), so in_ready_o = out_ready_i ||
// some stage is empty (combinational in out_ready_i). With out_ready_i high it takes one
// operation per cycle.
module fp_div_pipe #(
    parameter integer EXP_W = 8,    // exponent field width (3..15)
    parameter integer MAN_W = 23,   // fraction field width, hidden bit not counted (2..52)
    parameter integer ROWS  = 1,    // restoring rows (quotient bits) per pipeline stage, >= 1
    parameter integer TAG_W = 1     // width of the tag carried along with each operation
) (
    input  wire                 clk,
    input  wire                 rst,          // synchronous, active high: empties the pipe
    // operation stream in
    input  wire                 in_valid_i,
    output wire                 in_ready_o,
    input  wire [EXP_W+MAN_W:0] a_i,          // dividend: sign | exponent | fraction
    input  wire [EXP_W+MAN_W:0] b_i,          // divisor
    input  wire [TAG_W-1:0]     tag_i,        // returned unchanged with the result
    // result stream out
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [EXP_W+MAN_W:0] y_o,
    output wire [TAG_W-1:0]     tag_o
);
    localparam integer W      = 1 + EXP_W + MAN_W;
    localparam integer P      = MAN_W + 1;                  // significand bits
    localparam integer QW     = MAN_W + 3;                  // quotient bits produced
    localparam integer RW     = P + 2;                      // partial remainder (< 2*mb) + borrow
    localparam integer XW     = EXP_W + 2;                  // signed exponent width
    localparam integer NITER  = QW - 1;                     // rows after the leading 1
    localparam integer NST    = (NITER + ROWS - 1) / ROWS;  // row stages
    localparam integer STAGES = NST + 2;                    // decode, rows, round
    localparam [EXP_W-1:0] EMAX = {EXP_W{1'b1}};
    // special-result classes decided at decode (fp_div_dec's CLS_*)
    localparam [1:0] C_ZERO = 2'd1, C_INF = 2'd2, C_NAN = 2'd3;   // C_NUM = 0: the quotient
    // stage bundle: remainder, divisor, quotient bits, exponent, sign, class, tag
    localparam integer BW = RW + P + (QW - 1) + XW + 1 + 2 + TAG_W;

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W), .COUNTS_OK(ROWS >= 1)) u_check ();

    // ------------------------------------------------------------ pipeline control
    // en[k]: stage k loads (it is empty, or every stage after it can move); see pipe_ctrl.
    wire [STAGES-1:0] en;
    genvar k;
    pipe_ctrl #(.STAGES(STAGES)) u_ctrl (
        .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i), .en_o(en)
    );

    // ------------------------------------------------------- stage 0: decode
    wire [1:0]       in_cls;
    wire             in_s;
    wire [P-1:0]     mb, r1;                                        // r1 = r0 - mb
    wire [XW-1:0]    e_in;
    wire [W-1:0]     unused_spec;                                   // rebuilt at the end
    fp_div_dec #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_dec (
        .a_i(a_i), .b_i(b_i), .cls_o(in_cls), .spec_o(unused_spec), .s_o(in_s),
        .mb_o(mb), .r1_o(r1), .e_o(e_in)
    );
    wire [BW-1:0]    dec_d = {1'b0, r1, 1'b0, mb, {(QW-1){1'b0}}, e_in, in_s, in_cls, tag_i};

    // stage k's register is st_all[k*BW +: BW] (k = 0 decode, 1..NST rows)
    wire [BW*(NST+1)-1:0] st_all;
    stage_regs #(.WIDTH(BW), .N(1)) u_dec_reg (
        .clk(clk), .en_i(en[0]), .d_i(dec_d), .q_o(st_all[0 +: BW])
    );

    // ------------------------------------------------------- stages 1..NST: restoring rows
    generate
        for (k = 1; k <= NST; k = k + 1) begin : g_rows
            localparam integer NR = (k * ROWS <= NITER) ? ROWS : NITER - (k - 1) * ROWS;
            wire [BW-1:0] x = st_all[(k-1)*BW +: BW];
            reg  [RW-1:0] r;
            reg  [QW-2:0] q;
            reg  [RW-1:0] diff;
            integer j;
            always @* begin
                r = x[BW-1 -: RW];
                q = x[BW-RW-P-1 -: QW-1];
                for (j = 0; j < NR; j = j + 1) begin
                    diff = r - {2'b00, x[BW-RW-1 -: P]};
                    q    = {q[QW-3:0], ~diff[RW-1]};
                    r    = diff[RW-1] ? {r[RW-2:0], 1'b0} : {diff[RW-2:0], 1'b0};
                end
            end
            reg [BW-1:0] st_q;
            always @(posedge clk) begin
                if (en[k]) st_q <= {r, x[BW-RW-1 -: P], q, x[XW+3+TAG_W-1:0]};
            end
            assign st_all[k*BW +: BW] = st_q;
        end
    endgenerate

    // ------------------------------------------------------- last stage: round, specials
    wire [BW-1:0]    z = st_all[NST*BW +: BW];
    wire [RW-1:0]    z_r = z[BW-1 -: RW];
    wire [QW-2:0]    z_quo = z[BW-RW-P-1 -: QW-1];
    wire [XW-1:0]    z_e = z[TAG_W+3 +: XW];
    wire             z_s = z[TAG_W+2];
    wire [1:0]       z_cls = z[TAG_W +: 2];
    wire [TAG_W-1:0] z_tag = z[TAG_W-1:0];
    // the rounded quotient, or the special result fp_div_dec classified (its spec_o, rebuilt
    // from the class and the sign: the class is what travels down the pipe)
    wire [W-1:0]     rnd_y;
    fp_div_round #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_round (
        .q_i(z_quo), .rem_i(z_r), .e_i(z_e), .s_i(z_s), .y_o(rnd_y)
    );
    wire [W-1:0]     y_d = (z_cls == C_NAN)  ? {1'b0, EMAX, 1'b1, {(MAN_W-1){1'b0}}} :
                           (z_cls == C_INF)  ? {z_s, EMAX, {MAN_W{1'b0}}} :
                           (z_cls == C_ZERO) ? {z_s, {(W-1){1'b0}}} : rnd_y;

    stage_regs #(.WIDTH(W + TAG_W), .N(1)) u_out (
        .clk(clk), .en_i(en[STAGES-1]), .d_i({y_d, z_tag}), .q_o({y_o, tag_o})
    );

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, unused_spec};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
