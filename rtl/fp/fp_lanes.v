`default_nettype none
// fp_lanes: LANES floating-point adders or multipliers side by side, moving in lockstep.
//
// One valid/ready stream of LANES operations (a_i[W*k +: W] op b_i[W*k +: W] in lane k) plus
// SIDE_W bits of side data that ride along unchanged (the values a pipelined datapath needs
// further down). OP = 0: fp_add (sub_i[k] = 1: a - b), OP = 1: fp_mul (sub_i ignored).
// All operators take the same valid and the same ready, so their pipeline state is identical
// and operator 0's handshake speaks for all of them; it also carries the side data as its tag.
// Unfolded (FOLD = 1), arithmetic, latency and stall behaviour are exactly those of fp_add /
// fp_mul with STAGES: results appear STAGES cycles after the operation transfers, in order;
// in_ready_o depends combinationally on out_ready_i; one operation group per cycle.
//
// Folding (FOLD > 1, for a unit that need not take a group every cycle): NI =
// ceil(LANES / FOLD) operators serve the group in P = ceil(LANES / NI) phases, lanes
// [p*NI, p*NI + NI) in phase p, one phase per cycle. The group must stay on the inputs for
// those P cycles, as the stream rule already demands: in_ready_o rises with the last phase.
// The results of phases 0..P-2 wait in a register (hold_q) until the last phase's come out;
// then the whole group moves into a two-entry output buffer (out_q, presented with
// out_valid_o, and a skid register), so the operators go on while a folded successor reads
// it over its own P cycles, and in_ready_o depends on this group's registers, not on
// out_ready_i. A folded group takes one group per P cycles, its latency is STAGES + P, and
// the arithmetic of every lane is unchanged.
module fp_lanes #(
    parameter integer OP     = 0,    // 0: fp_add, 1: fp_mul
    parameter integer LANES  = 1,    // operations per group (>= 1)
    parameter integer EXP_W  = 8,    // exponent field width
    parameter integer MAN_W  = 23,   // fraction field width
    parameter integer STAGES = 2,    // pipeline registers = latency (>= 1)
    parameter integer SIDE_W = 1,    // side-data bits (>= 1)
    parameter integer FOLD   = 1     // phases the group may take (1: one group per cycle)
) (
    input  wire                             clk,
    input  wire                             rst,
    input  wire                             in_valid_i,
    output wire                             in_ready_o,
    input  wire [LANES*(EXP_W+MAN_W+1)-1:0] a_i,
    input  wire [LANES*(EXP_W+MAN_W+1)-1:0] b_i,
    input  wire [LANES-1:0]                 sub_i,
    input  wire [SIDE_W-1:0]                side_i,
    output wire                             out_valid_o,
    input  wire                             out_ready_i,
    output wire [LANES*(EXP_W+MAN_W+1)-1:0] y_o,
    output wire [SIDE_W-1:0]                side_o
);
    localparam integer W  = 1 + EXP_W + MAN_W;
    localparam integer NI = (LANES + FOLD - 1) / FOLD;   // operators
    localparam integer P  = (LANES + NI - 1) / NI;       // phases per group (<= FOLD)
    localparam integer PH_W = (P > 1) ? $clog2(P) : 1;   // phase counter bits
    localparam integer PH_N = P - 1;
    localparam [PH_W-1:0] PH_LAST = PH_N[PH_W-1:0];       // the last phase

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(SIDE_W),
               .COUNTS_OK(LANES >= 1 && FOLD >= 1 && STAGES >= 1)) u_check ();
    generate
        if (OP != 0 && OP != 1) begin : g_bad_op
            rtunit_param_error_fp_lanes_op u_err();
        end
    endgenerate

    // the operators' stream: NI lanes of one phase
    wire            op_in_valid, op_in_ready, op_out_valid, op_out_ready;
    wire [NI*W-1:0] op_a, op_b, op_y;
    wire [NI-1:0]   op_sub;
    wire [SIDE_W-1:0] op_side;

    wire [NI-1:0] rdy, vld;
    genvar k;
    generate
        for (k = 0; k < NI; k = k + 1) begin : g_lane
            localparam integer TW = (k == 0) ? SIDE_W : 1;
            wire [TW-1:0] tag_in, tag_out;
            if (k == 0) begin : g_lead
                assign tag_in  = side_i;
                assign op_side = tag_out;
            end else begin : g_follow
                assign tag_in = 1'b0;
                // verilator lint_off UNUSEDSIGNAL
                wire unused_tag = tag_out[0];
                // verilator lint_on UNUSEDSIGNAL
            end
            if (OP == 0) begin : g_add
                fp_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(STAGES), .TAG_W(TW)) u_op (
                    .clk(clk), .rst(rst), .in_valid_i(op_in_valid), .in_ready_o(rdy[k]),
                    .a_i(op_a[W*k +: W]), .b_i(op_b[W*k +: W]), .sub_i(op_sub[k]),
                    .tag_i(tag_in), .out_valid_o(vld[k]), .out_ready_i(op_out_ready),
                    .y_o(op_y[W*k +: W]), .tag_o(tag_out)
                );
            end else begin : g_mul
                fp_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(STAGES), .TAG_W(TW)) u_op (
                    .clk(clk), .rst(rst), .in_valid_i(op_in_valid), .in_ready_o(rdy[k]),
                    .a_i(op_a[W*k +: W]), .b_i(op_b[W*k +: W]), .tag_i(tag_in),
                    .out_valid_o(vld[k]), .out_ready_i(op_out_ready),
                    .y_o(op_y[W*k +: W]), .tag_o(tag_out)
                );
            end
        end

        if (P == 1) begin : g_direct
            assign op_a        = a_i;
            assign op_b        = b_i;
            assign op_sub      = sub_i;
            assign op_in_valid = in_valid_i;
            assign in_ready_o  = op_in_ready;
            assign out_valid_o = op_out_valid;
            assign op_out_ready = out_ready_i;
            assign y_o         = op_y;
            assign side_o      = op_side;
        end else begin : g_fold
            // the group padded to P phases of NI lanes (the padding lanes compute 0 op 0)
            wire [P*NI*W-1:0] a_pad, b_pad;
            wire [P*NI-1:0]   sub_pad;
            if (P * NI > LANES) begin : g_pad
                assign a_pad   = {{((P*NI - LANES)*W){1'b0}}, a_i};
                assign b_pad   = {{((P*NI - LANES)*W){1'b0}}, b_i};
                assign sub_pad = {{(P*NI - LANES){1'b0}}, sub_i};
            end else begin : g_nopad
                assign a_pad   = a_i;
                assign b_pad   = b_i;
                assign sub_pad = sub_i;
            end

            // input phase: which NI lanes the operators take this cycle
            reg  [PH_W-1:0] in_ph_q;
            wire [PH_W-1:0] in_ph_d = (in_ph_q == PH_LAST) ? {PH_W{1'b0}} : in_ph_q + 1'b1;
            assign op_a        = a_pad[in_ph_q*NI*W +: NI*W];
            assign op_b        = b_pad[in_ph_q*NI*W +: NI*W];
            assign op_sub      = sub_pad[in_ph_q*NI +: NI];
            assign op_in_valid = in_valid_i;
            assign in_ready_o  = op_in_ready && (in_ph_q == PH_LAST);

            // output phase: phases 0..P-2 go into hold_q at once; the last one completes the
            // group into a two-entry output buffer: out_q (presented) and a skid register
            // that takes the group while out_q waits. The operators' ready then depends on
            // this layer's registers only, so a chain of folded layers has no combinational
            // ready path through it.
            reg  [PH_W-1:0] out_ph_q;
            wire [PH_W-1:0] out_ph_d = (out_ph_q == PH_LAST) ? {PH_W{1'b0}} : out_ph_q + 1'b1;
            wire            out_last = (out_ph_q == PH_LAST);
            reg  [(P-1)*NI*W-1:0] hold_q;            // phase 0 in the low bits
            reg  [LANES*W-1:0]    out_q, skid_q;
            reg  [SIDE_W-1:0]     out_side_q, skid_side_q;
            reg                   out_valid_q, skid_valid_q;
            assign op_out_ready = !out_last || !skid_valid_q;
            assign out_valid_o  = out_valid_q;
            assign y_o          = out_q;
            wire [P*NI*W-1:0] y_all = {op_y, hold_q};
            wire              out_take = op_out_valid && op_out_ready && out_last;
            wire              head_free = !out_valid_q || out_ready_i;

            always @(posedge clk) begin
                if (rst) begin
                    in_ph_q      <= {PH_W{1'b0}};
                    out_ph_q     <= {PH_W{1'b0}};
                    out_valid_q  <= 1'b0;
                    skid_valid_q <= 1'b0;
                end else begin
                    if (op_in_valid && op_in_ready)   in_ph_q  <= in_ph_d;
                    if (op_out_valid && op_out_ready) out_ph_q <= out_ph_d;
                    if (head_free) begin
                        out_valid_q  <= skid_valid_q || out_take;
                        skid_valid_q <= 1'b0;
                    end else if (out_take) begin
                        skid_valid_q <= 1'b1;
                    end
                end
                // (out_take and a full skid register never meet: op_out_ready)
                if (head_free) begin
                    out_q      <= skid_valid_q ? skid_q : y_all[LANES*W-1:0];
                    out_side_q <= skid_valid_q ? skid_side_q : op_side;
                end
                if (!head_free && out_take) begin
                    skid_q      <= y_all[LANES*W-1:0];
                    skid_side_q <= op_side;
                end
            end
            if (P == 2) begin : g_hold1
                always @(posedge clk)
                    if (op_out_valid && !out_last) hold_q <= op_y;
            end else begin : g_holdn
                always @(posedge clk)
                    if (op_out_valid && !out_last) hold_q <= {op_y, hold_q[(P-1)*NI*W-1:NI*W]};
            end
            assign side_o = out_side_q;
            // verilator lint_off UNUSEDSIGNAL
            wire unused_pad = &{1'b0, y_all};
            // verilator lint_on UNUSEDSIGNAL
        end
    endgenerate
    assign op_in_ready  = rdy[0];
    assign op_out_valid = vld[0];
    // operators 1.. move in lockstep with operator 0; their handshakes and (fp_mul) sub_i
    // are unused
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, rdy, vld, op_sub};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
