`default_nettype none
// fp_div - iterative floating-point divider: y = a / b, BITS quotient bits per cycle.
//
// Arithmetic (docs/arithmetic.md, identical to host/rtunit/model/softfloat.py FloatFormat.div):
// inputs with a zero exponent field read as signed zero (DAZ); the exact quotient is rounded
// to MAN_W+1 significant bits, round-to-nearest-even, with an unbounded exponent; then a
// biased exponent >= 2^EXP_W-1 gives infinity and <= 0 gives zero (FTZ after rounding). The
// sign is the xor of the operand signs. x/0 = inf, x/inf = 0, and NaN inputs, 0/0 and
// inf/inf give the canonical NaN (sign 0, exponent all ones, fraction MSB set).
//
// Datapath (restoring division on the significands ma, mb in [2^MAN_W, 2^(MAN_W+1));
// decode in fp_div_dec, rounding in fp_div_round):
// on acceptance the first quotient bit is known to be 1 once the dividend is normalized
// (r0 = ma if ma >= mb, else 2*ma, so that r0/mb lies in [1, 2)), so the load cycle stores
// r = 2*(r0 - mb) and q = 1. Each step compares r with mb, appends the quotient bit,
// subtracts if it was 1 and doubles r; a cycle chains BITS steps (1 or 2), for
// ceil((MAN_W+2)/BITS) cycles. That yields MAN_W+3 quotient bits (hidden bit, MAN_W fraction
// bits, a round bit and one more) and a remainder whose non-zero-ness is the sticky bit; when
// BITS does not divide MAN_W+2, the one bit produced beyond them joins the sticky bit (it is
// 1, or the remainder after it is non-zero, exactly when the remainder before it is
// non-zero). One more cycle rounds to nearest even by a single
// increment of {exponent, fraction}, applies overflow / FTZ and registers the result.
// Special operands (zero, subnormal, inf, NaN) skip the iteration: their result is known
// at acceptance and is registered directly.
//
// Driving it: a valid/ready stream that holds one operation at a time. An operation
// (a_i, b_i, tag_i) transfers on a rising edge with in_valid_i && in_ready_o. The result
// then appears on y_o/tag_o with out_valid_o, ceil((MAN_W+2)/BITS)+2 cycles later for
// finite non-zero operands (MAN_W+4 with BITS = 1) and 1 cycle later for special ones, and
// is held until a rising edge with out_ready_i. in_ready_o is high while the unit is idle,
// and also in the cycle its result is being taken (out_valid_o && out_ready_i, so in_ready_o
// depends combinationally on out_ready_i): back to back, one division per latency.
module fp_div #(
    parameter integer EXP_W = 8,    // exponent field width (3..15)
    parameter integer MAN_W = 23,   // fraction field width, hidden bit not counted (2..52)
    parameter integer TAG_W = 1,    // width of the tag carried along with each operation
    parameter integer BITS  = 1     // quotient bits per cycle (1, 2)
) (
    input  wire                 clk,
    input  wire                 rst,          // synchronous, active high: drops any operation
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
    localparam integer W   = 1 + EXP_W + MAN_W;
    localparam integer P   = MAN_W + 1;                 // significand bits
    localparam integer QW  = MAN_W + 3;                 // quotient bits produced
    localparam integer RW  = P + 2;                     // partial remainder (< 2*mb) + borrow
    localparam integer XW  = EXP_W + 2;                 // signed exponent width
    localparam integer NB  = QW - 1;                    // bits the iteration produces
    localparam integer STEPS = (NB + BITS - 1) / BITS;  // iteration cycles
    localparam integer XB  = STEPS * BITS - NB;         // bits beyond them (0 or 1)
    localparam integer CW  = $clog2(STEPS + 1);         // iteration counter width
    localparam integer LAST = STEPS - 1;                // counter value of the final cycle
    localparam [1:0]   CLS_NUM = 2'd0;                  // fp_div_dec: finite non-zero quotient

    localparam [1:0] S_IDLE  = 2'd0;                    // waiting for an operation
    localparam [1:0] S_ITER  = 2'd1;                    // producing quotient bits
    localparam [1:0] S_ROUND = 2'd2;                    // rounding, result register loads
    localparam [1:0] S_DONE  = 2'd3;                    // result valid, waiting for ready

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W)) u_check ();
    generate
        if (BITS != 1 && BITS != 2) begin : g_bad_bits
            rtunit_param_error_fp_div_bits u_err();
        end
    endgenerate

    reg  [1:0]       state_q;
    reg  [RW-1:0]    r_q;            // partial remainder, always < 2*mb
    reg  [P-1:0]     d_q;            // divisor significand mb
    reg  [NB+XB-1:0] q_q;            // quotient bits after the leading 1 (shifted in at the LSB)
    reg  [CW-1:0]    cnt_q;          // quotient bits produced after the first, minus one
    reg  [XW-1:0]    e_q;            // biased exponent of the quotient's leading bit
    reg              s_q;            // result sign
    reg  [W-1:0]     y_q;
    reg  [TAG_W-1:0] tag_q;

    wire take  = (state_q == S_DONE) && out_ready_i;
    wire ready = (state_q == S_IDLE) || take;
    wire start = in_valid_i && ready;

    assign in_ready_o  = ready;
    assign out_valid_o = (state_q == S_DONE);
    assign y_o         = y_q;
    assign tag_o       = tag_q;

    // ------------------------------------------------------- acceptance: decode, load
    wire [1:0]       in_cls;
    wire [W-1:0]     spec_y;
    wire             in_s;
    wire [P-1:0]     mb, r1;
    wire [XW-1:0]    e_in;
    fp_div_dec #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_dec (
        .a_i(a_i), .b_i(b_i), .cls_o(in_cls), .spec_o(spec_y), .s_o(in_s),
        .mb_o(mb), .r1_o(r1), .e_o(e_in)
    );
    wire             in_spec = (in_cls != CLS_NUM);                 // result known now

    // ------------------------------------------------------- iteration: BITS bits per cycle
    wire [RW-1:0] diff1 = r_q - {2'b00, d_q};
    wire          qbit1 = ~diff1[RW-1];                             // r >= mb
    wire [RW-1:0] r1_nx = qbit1 ? {diff1[RW-2:0], 1'b0} : {r_q[RW-2:0], 1'b0};
    wire [RW-1:0] diff2 = r1_nx - {2'b00, d_q};
    wire          qbit2 = ~diff2[RW-1];
    wire [RW-1:0] r2_nx = qbit2 ? {diff2[RW-2:0], 1'b0} : {r1_nx[RW-2:0], 1'b0};
    wire [RW-1:0] r_nx  = (BITS == 2) ? r2_nx : r1_nx;
    wire [NB+XB-1:0] q_nx;
    generate
        if (BITS == 2) begin : g_q2
            assign q_nx = {q_q[NB+XB-3:0], qbit1, qbit2};
        end else begin : g_q1
            assign q_nx = {q_q[NB+XB-2:0], qbit1};
        end
    endgenerate
    // the bit beyond the MAN_W+3 (XB = 1) is part of the sticky bit
    wire          xbit  = (XB == 1) ? q_q[0] : 1'b0;
    wire [RW-1:0] rem   = {r_q[RW-1:1], r_q[0] | xbit};

    // ------------------------------------------------------- rounding
    wire [W-1:0] rnd_y;
    fp_div_round #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_round (
        .q_i(q_q[NB+XB-1:XB]), .rem_i(rem), .e_i(e_q), .s_i(s_q), .y_o(rnd_y)
    );

    // ------------------------------------------------------- control
    always @(posedge clk) begin
        if (rst) begin
            state_q <= S_IDLE;
        end else begin
            case (state_q)
                S_IDLE:  if (start) state_q <= in_spec ? S_DONE : S_ITER;
                S_ITER:  if (cnt_q == LAST[CW-1:0]) state_q <= S_ROUND;
                S_ROUND: state_q <= S_DONE;
                S_DONE:  if (take) state_q <= start ? (in_spec ? S_DONE : S_ITER) : S_IDLE;
                default: state_q <= S_IDLE;
            endcase
        end
    end

    // datapath registers (no reset needed: qualified by state_q)
    always @(posedge clk) begin
        if (start) begin
            r_q   <= {1'b0, r1, 1'b0};
            d_q   <= mb;
            q_q   <= {(NB+XB){1'b0}};
            cnt_q <= {CW{1'b0}};
            e_q   <= e_in;
            s_q   <= in_s;
            tag_q <= tag_i;
            if (in_spec) y_q <= spec_y;
        end else if (state_q == S_ITER) begin
            r_q   <= r_nx;
            q_q   <= q_nx;
            cnt_q <= cnt_q + {{(CW-1){1'b0}}, 1'b1};
        end else if (state_q == S_ROUND) begin
            y_q   <= rnd_y;
        end
    end
endmodule
`default_nettype wire
