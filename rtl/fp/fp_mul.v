`default_nettype none
// fp_mul - pipelined floating-point multiplier: y = a * b.
//
// Arithmetic (docs/arithmetic.md, identical to host/rtunit/model/softfloat.py FloatFormat.mul):
// inputs with a zero exponent field read as signed zero (DAZ); the exact product of the two
// (MAN_W+1)-bit significands is rounded to MAN_W+1 bits, round-to-nearest-even, with an
// unbounded exponent; a biased exponent >= 2^EXP_W-1 then gives infinity and <= 0 gives zero,
// both with the xor of the signs (FTZ after rounding). NaN inputs and 0 * inf give the
// canonical NaN (sign 0, exponent all ones, fraction MSB set).
//
// Datapath: (1) the full significand product (a DSP multiply on both families) and the
// exponent sum; (2) a one-bit normalization, round-to-nearest-even as one increment of
// {exponent, fraction}, overflow/FTZ and special-value selection.
//
// Driving it: exactly as fp_add. An operation (a_i, b_i, tag_i) transfers on a rising edge
// with in_valid_i && in_ready_o; its result appears on y_o/tag_o with out_valid_o STAGES
// cycles later if out_ready_i was high; results leave in order; every stage holds while its
// successor is full and stalled, so in_ready_o = out_ready_i || some stage is empty (it
// depends combinationally on out_ready_i). STAGES = 1 registers only the result, 2 adds a
// register after the multiplier; every further stage is an extra register at the output.
module fp_mul #(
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
    input  wire [TAG_W-1:0]     tag_i,        // returned unchanged with the result
    // result stream out
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [EXP_W+MAN_W:0] y_o,
    output wire [TAG_W-1:0]     tag_o
);
    localparam integer W  = 1 + EXP_W + MAN_W;
    localparam integer P  = MAN_W + 1;                     // significand bits
    localparam integer XW = EXP_W + 2;                     // signed exponent width
    localparam [EXP_W-1:0] EMAX = {EXP_W{1'b1}};
    localparam [XW-1:0]    BIAS = {3'b000, {(EXP_W-1){1'b1}}};
    localparam integer SLOT_Y = (STAGES >= 2) ? 1 : 0;    // stage of the result register
    localparam integer NOUT   = STAGES - SLOT_Y;           // result reg + extra delays

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W), .COUNTS_OK(STAGES >= 1)) u_check ();

    // ------------------------------------------------------------ pipeline control
    // en[k]: stage k loads (it is empty, or every stage after it can move); see pipe_ctrl.
    wire [STAGES-1:0] en;
    pipe_ctrl #(.STAGES(STAGES)) u_ctrl (
        .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i), .en_o(en)
    );

    // --------------------------------------------------- phase 1: multiply
    wire [EXP_W-1:0] ea = a_i[W-2:MAN_W];
    wire [EXP_W-1:0] eb = b_i[W-2:MAN_W];
    wire             za = ~(|ea);
    wire             zb = ~(|eb);
    wire             ta = &ea;                              // inf or NaN
    wire             tb = &eb;
    wire             na = ta & (|a_i[MAN_W-1:0]);
    wire             nb = tb & (|b_i[MAN_W-1:0]);
    wire             p1_nan  = na | nb | (ta & zb) | (tb & za);
    wire             p1_inf  = ta | tb;                     // overridden by p1_nan
    wire             p1_zero = za | zb;                     // overridden by the two above
    wire             p1_s    = a_i[W-1] ^ b_i[W-1];
    wire [P-1:0]     ma = {1'b1, a_i[MAN_W-1:0]};
    wire [P-1:0]     mb = {1'b1, b_i[MAN_W-1:0]};
    wire [2*P-1:0]   prod = ma * mb;
    // biased exponent of the product's bit 2P-2 (the MSB when there is no carry)
    wire [XW-1:0]    e_sum = {2'b00, ea} + {2'b00, eb} - BIAS;

    localparam integer B1W = 4 + XW + 2 * P + TAG_W;
    wire [B1W-1:0] b1_d = {p1_s, p1_nan, p1_inf, p1_zero, e_sum, prod, tag_i};
    wire [B1W-1:0] b1;                                      // registered with STAGES >= 2
    stage_regs #(.WIDTH(B1W), .N((STAGES >= 2) ? 1 : 0)) u_b1 (
        .clk(clk), .en_i(en[0]), .d_i(b1_d), .q_o(b1)
    );

    // ---------------------------------------- phase 2: normalize, round, pack
    wire             q1_s, q1_nan, q1_inf, q1_zero;
    wire [XW-1:0]    q1_e;
    wire [2*P-1:0]   q1_p;
    wire [TAG_W-1:0] q1_tag;
    assign {q1_s, q1_nan, q1_inf, q1_zero, q1_e, q1_p, q1_tag} = b1;

    wire             hi  = q1_p[2*P-1];
    wire [2*P-1:0]   nrm = hi ? q1_p : {q1_p[2*P-2:0], 1'b0};     // MSB at 2P-1
    wire [MAN_W-1:0] f   = nrm[2*P-2 -: MAN_W];
    wire             g   = nrm[P-1];
    wire             st  = |nrm[P-2:0];
    wire [XW-1:0]    e_n = q1_e + {{(XW-1){1'b0}}, hi};
    wire             up  = g & (st | f[0]);
    wire [XW+MAN_W-1:0] rnd = {e_n, f} + {{(XW+MAN_W-1){1'b0}}, up};
    wire [XW-1:0]    e_fin = rnd[XW+MAN_W-1:MAN_W];
    wire             ovf = $signed(e_fin) >= $signed({2'b00, EMAX});
    wire             unf = e_fin[XW-1] | (e_fin == {XW{1'b0}});

    reg [W-1:0] y_d;
    always @* begin
        if (q1_nan) begin
            y_d = {1'b0, EMAX, 1'b1, {(MAN_W-1){1'b0}}};
        end else if (q1_inf || (!q1_zero && ovf)) begin
            y_d = {q1_s, EMAX, {MAN_W{1'b0}}};
        end else if (q1_zero || unf) begin
            y_d = {q1_s, {(W-1){1'b0}}};
        end else begin
            y_d = {q1_s, e_fin[EXP_W-1:0], rnd[MAN_W-1:0]};
        end
    end

    // ------------------------------------------ result register (+ extra delays)
    stage_regs #(.WIDTH(W + TAG_W), .N(NOUT)) u_out (
        .clk(clk), .en_i(en[SLOT_Y +: NOUT]), .d_i({y_d, q1_tag}), .q_o({y_o, tag_o})
    );
endmodule
`default_nettype wire
