`default_nettype none
// fp_add - pipelined floating-point adder/subtractor: y = a + b (sub_i = 0) or a - b.
//
// Arithmetic (docs/arithmetic.md, identical to host/rtunit/model/softfloat.py FloatFormat.add/sub):
// inputs with a zero exponent field read as signed zero (DAZ); the exact sum is rounded to
// MAN_W+1 significant bits, round-to-nearest-even, with an unbounded exponent, then a biased
// exponent >= 2^EXP_W-1 gives infinity and <= 0 gives zero of the result's sign (FTZ after
// rounding). x + (-x) = +0, (-0) + (-0) = -0, inf - inf and NaN inputs give the canonical NaN
// (sign 0, exponent all ones, fraction MSB set).
//
// Datapath: (1) order the operands by magnitude, align the smaller significand with a
// barrel shifter whose shifted-out bits are ORed into a sticky LSB (3 guard bits); (2) one
// add/subtract and a leading-zero normalizing shifter; (3) round-to-nearest-even by one
// increment of {exponent, fraction}, overflow/FTZ and special-value selection.
//
// Driving it: an AXI-Stream-style pipeline. An operation (a_i, b_i, sub_i, tag_i) transfers
// on a rising edge with in_valid_i && in_ready_o; its result appears on y_o/tag_o with
// out_valid_o exactly STAGES cycles later if out_ready_i was high, and results leave in
// order. Every stage holds while its successor is full and stalled (bubbles collapse), so
// in_ready_o = out_ready_i || some stage is empty: with out_ready_i always high the unit
// takes one operation per cycle. in_ready_o depends combinationally on out_ready_i.
// STAGES = 1 registers only the result; 2 adds a register after the alignment; 3 also one
// after the normalization; every further stage is an extra register at the output.
module fp_add #(
    parameter integer EXP_W  = 8,   // exponent field width (3..15)
    parameter integer MAN_W  = 23,  // fraction field width, hidden bit not counted (2..52)
    parameter integer STAGES = 2,   // pipeline registers = latency in cycles (>= 1)
    parameter integer TAG_W  = 1    // width of the tag carried along with each operation
) (
    input  wire                 clk,
    input  wire                 rst,          // synchronous, active high: empties the pipe
    // operation stream in
    input  wire                 in_valid_i,
    output wire                 in_ready_o,
    input  wire [EXP_W+MAN_W:0] a_i,          // sign | exponent | fraction
    input  wire [EXP_W+MAN_W:0] b_i,
    input  wire                 sub_i,        // 1: y = a - b
    input  wire [TAG_W-1:0]     tag_i,        // returned unchanged with the result
    // result stream out
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [EXP_W+MAN_W:0] y_o,
    output wire [TAG_W-1:0]     tag_o
);
    localparam integer W   = 1 + EXP_W + MAN_W;
    localparam integer P   = MAN_W + 1;                     // significand bits
    localparam integer G   = 3;                             // guard bits (sticky jammed)
    localparam integer AW  = P + G;                         // aligned significand width
    localparam integer SW  = AW + 1;                        // sum width (carry bit on top)
    localparam integer NSH = $clog2(AW + 1);                // alignment shifter levels
    localparam integer NLZ = $clog2(SW);                    // normalization shifter levels
    localparam integer DW  = (EXP_W > NSH) ? EXP_W : NSH;   // exponent difference width
    localparam integer XW  = ((EXP_W > NLZ) ? EXP_W : NLZ) + 2;  // signed exponent width
    localparam [EXP_W-1:0] EMAX = {EXP_W{1'b1}};
    localparam integer SLOT_Y = (STAGES >= 3) ? 2 : STAGES - 1;  // stage of the result reg
    localparam integer NOUT   = STAGES - SLOT_Y;                 // result reg + extra delays

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W), .COUNTS_OK(STAGES >= 1)) u_check ();

    // ------------------------------------------------------------ pipeline control
    // en[k]: stage k loads (it is empty, or every stage after it can move); see pipe_ctrl.
    wire [STAGES-1:0] en;
    pipe_ctrl #(.STAGES(STAGES)) u_ctrl (
        .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i), .en_o(en)
    );

    // ------------------------------------------------- phase 1: order and align
    wire             sa     = a_i[W-1];
    wire             sb     = b_i[W-1] ^ sub_i;
    wire             swap   = b_i[W-2:0] > a_i[W-2:0];
    wire [W-2:0]     big    = swap ? b_i[W-2:0] : a_i[W-2:0];
    wire [W-2:0]     sml  = swap ? a_i[W-2:0] : b_i[W-2:0];
    wire [EXP_W-1:0] e_big  = big[W-2:MAN_W];
    wire [EXP_W-1:0] e_sml  = sml[W-2:MAN_W];
    wire             big_top = &e_big;                      // big is inf or NaN
    wire             eff_sub = sa ^ sb;
    // NaN magnitudes exceed inf's, so "some operand is NaN" = "big is NaN"; inf - inf has
    // both magnitudes at the top.
    wire             p1_nan  = big_top & ((|big[MAN_W-1:0]) | (eff_sub & (&e_sml)));
    // DAZ: a zero exponent field contributes nothing (sml), or makes both zero (big).
    wire             sml_nz  = |e_sml;
    wire [P-1:0]     m_sml   = {sml_nz, sml[MAN_W-1:0] & {MAN_W{sml_nz}}};

    reg  [DW-1:0]    d;
    reg  [AW-1:0]    al;
    reg              st;
    integer          i;
    always @* begin
        d = {DW{1'b0}};
        d[EXP_W-1:0] = e_big - e_sml;
        al = {m_sml, {G{1'b0}}};
        st = 1'b0;
        for (i = 0; i < NSH; i = i + 1) begin
            if (d[i]) begin
                st = st | (|(al & ({AW{1'b1}} >> (AW - (1 << i)))));
                al = al >> (1 << i);
            end
        end
        if (|(d >> NSH)) begin                              // shifted out entirely
            st = |m_sml;
            al = {AW{1'b0}};
        end
        al[0] = al[0] | st;
    end

    // bundle 1: sign of big, sign of an exact zero result, effective subtraction, NaN,
    // inf (big is inf), both operands zero, big's exponent and fraction, aligned sml.
    localparam integer B1W = 6 + EXP_W + MAN_W + AW + TAG_W;
    wire [B1W-1:0] b1_d = {swap ? sb : sa, sa & sb, eff_sub, p1_nan, big_top, ~(|e_big),
                           e_big, big[MAN_W-1:0], al, tag_i};
    wire [B1W-1:0] b1;                                      // registered with STAGES >= 2
    stage_regs #(.WIDTH(B1W), .N((STAGES >= 2) ? 1 : 0)) u_b1 (
        .clk(clk), .en_i(en[0]), .d_i(b1_d), .q_o(b1)
    );

    // ------------------------------------------- phase 2: add and normalize
    wire             q1_s, q1_sz, q1_sub, q1_nan, q1_inf, q1_zin;
    wire [EXP_W-1:0] q1_e;
    wire [MAN_W-1:0] q1_f;
    wire [AW-1:0]    q1_al;
    wire [TAG_W-1:0] q1_tag;
    assign {q1_s, q1_sz, q1_sub, q1_nan, q1_inf, q1_zin, q1_e, q1_f, q1_al, q1_tag} = b1;

    // big >= sml in magnitude, so the difference is never negative.
    wire [SW-1:0] sum = {2'b01, q1_f, {G{1'b0}}} + ({1'b0, q1_al} ^ {SW{q1_sub}})
                        + {{(SW-1){1'b0}}, q1_sub};

    reg [SW-1:0]  nrm;
    reg [NLZ-1:0] lz;
    reg [XW-1:0]  e_res;
    always @* begin
        nrm = sum;
        lz = {NLZ{1'b0}};
        for (i = NLZ - 1; i >= 0; i = i - 1) begin
            if ((nrm >> (SW - (1 << i))) == {SW{1'b0}}) begin
                nrm = nrm << (1 << i);
                lz[i] = 1'b1;
            end
        end
        // leading one at SW-1 <=> exponent e_big + 1 (the carry position)
        e_res = {{(XW-EXP_W){1'b0}}, q1_e} + {{(XW-1){1'b0}}, 1'b1} - {{(XW-NLZ){1'b0}}, lz};
    end

    // bundle 2: signs, zero result, NaN, inf, exponent, fraction, guard, sticky.
    localparam integer B2W = 5 + XW + MAN_W + 2 + TAG_W;
    wire [B2W-1:0] b2_d = {q1_s, q1_sz, q1_zin | ~nrm[SW-1], q1_nan, q1_inf, e_res,
                           nrm[SW-2 -: MAN_W], nrm[SW-1-P], |nrm[SW-2-P:0], q1_tag};
    wire [B2W-1:0] b2;                                      // registered with STAGES >= 3
    stage_regs #(.WIDTH(B2W), .N((STAGES >= 3) ? 1 : 0)) u_b2 (
        .clk(clk), .en_i(en[(STAGES >= 3) ? 1 : 0]), .d_i(b2_d), .q_o(b2)
    );

    // ------------------------------------------------------ phase 3: round, pack
    wire             q2_s, q2_sz, q2_zero, q2_nan, q2_inf, q2_g, q2_st;
    wire [XW-1:0]    q2_e;
    wire [MAN_W-1:0] q2_f;
    wire [TAG_W-1:0] q2_tag;
    assign {q2_s, q2_sz, q2_zero, q2_nan, q2_inf, q2_e, q2_f, q2_g, q2_st, q2_tag} = b2;

    wire             up = q2_g & (q2_st | q2_f[0]);
    wire [XW+MAN_W-1:0] rnd = {q2_e, q2_f} + {{(XW+MAN_W-1){1'b0}}, up};
    wire [XW-1:0]    e_fin = rnd[XW+MAN_W-1:MAN_W];
    wire             ovf = $signed(e_fin) >= $signed({{(XW-EXP_W){1'b0}}, EMAX});
    wire             unf = e_fin[XW-1] | (e_fin == {XW{1'b0}});

    reg [W-1:0] y_d;
    always @* begin
        if (q2_nan) begin
            y_d = {1'b0, EMAX, 1'b1, {(MAN_W-1){1'b0}}};
        end else if (q2_inf) begin
            y_d = {q2_s, EMAX, {MAN_W{1'b0}}};
        end else if (q2_zero) begin
            y_d = {q2_sz, {(W-1){1'b0}}};
        end else if (ovf) begin
            y_d = {q2_s, EMAX, {MAN_W{1'b0}}};
        end else if (unf) begin
            y_d = {q2_s, {(W-1){1'b0}}};
        end else begin
            y_d = {q2_s, e_fin[EXP_W-1:0], rnd[MAN_W-1:0]};
        end
    end

    // ------------------------------------------ result register (+ extra delays)
    stage_regs #(.WIDTH(W + TAG_W), .N(NOUT)) u_out (
        .clk(clk), .en_i(en[SLOT_Y +: NOUT]), .d_i({y_d, q2_tag}), .q_o({y_o, tag_o})
    );
endmodule
`default_nettype wire
