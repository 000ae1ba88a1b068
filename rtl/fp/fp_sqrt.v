`default_nettype none
// fp_sqrt - iterative floating-point square root: y = sqrt(a), one root bit per cycle.
//
// Arithmetic (docs/frame.md "Units", identical to host/rtunit/model/softfloat.py
// FloatFormat.sqrt): an input with a zero exponent field reads as a zero of its sign (DAZ),
// so sqrt(+-0) = +-0 (a subnormal gives the zero of its sign); the exact root of a normal
// positive number is rounded to MAN_W+1 significant bits, round-to-nearest-even; it is always
// normal (nothing overflows or flushes). sqrt(+inf) = +inf; a negative non-zero operand
// (-inf included) or a NaN gives the canonical NaN (sign 0, exponent all ones, fraction MSB
// set), as the other fp_* units.
//
// Datapath (restoring digit recurrence, the shape of fp_div): a = m * 2^E with the
// significand m in [1, 2); if E is odd the radicand is 2m (and E - 1), so it lies in [1, 4)
// and the root in [1, 2) with biased exponent (e + bias) >> 1 of the exponent field e. As an
// integer the radicand X has MAN_W+2 bits; the root of N = X * 2^(MAN_W+2) has MAN_W+2 bits
// (the hidden bit, MAN_W fraction bits, a round bit) and its remainder N - root^2 is zero
// exactly when the root is exact (the sticky bit). The recurrence takes N two bits at a
// time from the top: R = 4R + next pair, T = 4Q + 1, if R >= T the root bit is 1 and
// R -= T, Q = 2Q + bit. The top pair of N is non-zero, so the first root bit is 1 and the
// load cycle stores Q = 1, R = pair - 1; the MAN_W+1 further bits take one cycle each. One
// more cycle rounds to nearest even by a single increment of {exponent, fraction} and
// registers the result. Special operands (zero, subnormal, negative, inf, NaN) skip the
// iteration: their result is known at acceptance and is registered directly.
//
// Driving it: a valid/ready stream that holds one operation at a time, as fp_div. An
// operation (a_i, tag_i) transfers on a rising edge with in_valid_i && in_ready_o. The result
// appears on y_o/tag_o with out_valid_o MAN_W+3 cycles later for a positive normal operand
// and 1 cycle later for a special one, and is held until a rising edge with out_ready_i.
// in_ready_o is high while the unit is idle, and also in the cycle its result is being taken
// (out_valid_o && out_ready_i, so in_ready_o depends combinationally on out_ready_i): back to
// back, one root per latency.
module fp_sqrt #(
    parameter integer EXP_W = 8,    // exponent field width (3..15)
    parameter integer MAN_W = 23,   // fraction field width, hidden bit not counted (2..52)
    parameter integer TAG_W = 1     // width of the tag carried along with each operation
) (
    input  wire                 clk,
    input  wire                 rst,          // synchronous, active high: drops any operation
    // operation stream in
    input  wire                 in_valid_i,
    output wire                 in_ready_o,
    input  wire [EXP_W+MAN_W:0] a_i,          // radicand: sign | exponent | fraction
    input  wire [TAG_W-1:0]     tag_i,        // returned unchanged with the result
    // result stream out
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [EXP_W+MAN_W:0] y_o,
    output wire [TAG_W-1:0]     tag_o
);
    localparam integer W    = 1 + EXP_W + MAN_W;
    localparam integer QW   = MAN_W + 2;                 // root bits: hidden, fraction, round
    localparam integer RW   = MAN_W + 3;                 // remainder (<= 2Q)
    localparam integer TW   = MAN_W + 5;                 // 4R + pair, 4Q + 1 and a borrow
    localparam integer STEPS = MAN_W + 1;                // iteration cycles
    localparam integer CW   = $clog2(STEPS + 1);         // iteration counter width
    localparam integer LAST = STEPS - 1;                 // counter value of the final cycle
    localparam [EXP_W-1:0] EMAX = {EXP_W{1'b1}};
    localparam [EXP_W-1:0] BIAS_H = {2'b00, {(EXP_W-2){1'b1}}};   // bias >> 1 (bias is odd)

    localparam [1:0] S_IDLE  = 2'd0;                     // waiting for an operation
    localparam [1:0] S_ITER  = 2'd1;                     // producing root bits
    localparam [1:0] S_ROUND = 2'd2;                     // rounding, result register loads
    localparam [1:0] S_DONE  = 2'd3;                     // result valid, waiting for ready

    // the float units' shared parameter checks (3..15 exponent, 2..52 fraction bits, TAG_W >= 1)
    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W)) u_check ();

    reg  [1:0]       state_q;
    reg  [RW-1:0]    r_q;            // partial remainder
    reg  [QW-1:0]    q_q;            // root bits so far (shifted in at the LSB)
    reg  [MAN_W-1:0] n_q;            // radicand bits still to come (then zeros)
    reg  [CW-1:0]    cnt_q;          // root bits produced after the first, minus one
    reg  [EXP_W-1:0] e_q;            // biased exponent of the root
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
    wire [EXP_W-1:0] ea   = a_i[W-2:MAN_W];
    wire [MAN_W-1:0] fa   = a_i[MAN_W-1:0];
    wire             sa   = a_i[W-1];
    wire             za   = ~(|ea);                             // zero or subnormal
    wire             ta   = &ea;                                // inf or NaN
    wire             in_spec = za | ta | sa;
    wire [W-1:0]     spec_y = za ? {sa, {(W-1){1'b0}}} :
                              (sa | (|fa)) ? {1'b0, EMAX, 1'b1, {(MAN_W-1){1'b0}}} :
                                             {1'b0, EMAX, {MAN_W{1'b0}}};
    // E = ea - bias is odd exactly when ea is even (the bias is odd): radicand 2m
    wire             odd  = ~ea[0];
    wire [MAN_W+1:0] x_in = odd ? {1'b1, fa, 1'b0} : {2'b01, fa};
    // (ea + bias) >> 1 = (ea >> 1) + (bias >> 1) + ea[0]
    wire [EXP_W-1:0] e_rt = {1'b0, ea[EXP_W-1:1]} + BIAS_H + {{(EXP_W-1){1'b0}}, ea[0]};
    wire [1:0]       pair0 = x_in[MAN_W+1:MAN_W];               // 1, 2 or 3

    // ------------------------------------------------------- iteration: one bit per cycle
    wire [TW-1:0] r4   = {r_q, n_q[MAN_W-1:MAN_W-2]};
    wire [TW-1:0] t4   = {1'b0, q_q, 2'b01};
    wire [TW-1:0] diff = r4 - t4;
    wire          qbit = ~diff[TW-1];                           // r4 >= t4 (no borrow)
    wire [RW-1:0] r_nx = qbit ? diff[RW-1:0] : r4[RW-1:0];

    // ------------------------------------------------------- rounding
    wire             rb   = q_q[0];
    wire             st   = |r_q;
    wire             up   = rb & (st | q_q[1]);
    wire [W-2:0]     rnd  = {e_q, q_q[MAN_W:1]} + {{(W-2){1'b0}}, up};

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
            r_q   <= {{(RW-2){1'b0}}, pair0 - 2'd1};
            q_q   <= {{(QW-1){1'b0}}, 1'b1};
            n_q   <= x_in[MAN_W-1:0];
            cnt_q <= {CW{1'b0}};
            e_q   <= e_rt;
            tag_q <= tag_i;
            if (in_spec) y_q <= spec_y;
        end else if (state_q == S_ITER) begin
            r_q   <= r_nx;
            q_q   <= {q_q[QW-2:0], qbit};
            n_q   <= n_q << 2;
            cnt_q <= cnt_q + {{(CW-1){1'b0}}, 1'b1};
        end else if (state_q == S_ROUND) begin
            y_q   <= {1'b0, rnd};
        end
    end
endmodule
`default_nettype wire
