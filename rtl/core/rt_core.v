`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// verilator lint_off PINCONNECTEMPTY
// (unused outputs of the comparators are left open on purpose)
// rt_core: BVH traversal and ray/triangle intersection for one ray at a time.
//
// Takes ray records on the ray stream and returns one result per ray on the hit stream, in
// order. The traversal is exactly docs/architecture.md "Traversal": ray setup (1/d on fp_div),
// then per node record: fetch 14 words (the 12 bounds stream straight into rt_box, the two
// meta words are kept), test the hit leaf children's triangles nearer-first with the
// intersector (13 words each, the 13th is the primitive id): rt_tri (Moller-Trumbore on
// p0 e1 e2 n records) or rt_tri_wt (watertight, on p0 p1 p2 n records; its per-ray shear setup
// is started by a pulse when the ray is accepted and runs during the first node visits),
// descend into the nearer hit inner child and
// push the farther one with its entry distance, pop (skipping entries beyond the closest hit)
// when nothing is left. Any-hit rays end at their first accepted hit.
//
// Quantized boxes (QBOX = 1, docs/architecture.md "Quantized boxes"): the node memory starts
// with QHEADER_WORDS scene-header words, which the ray setup reads while it divides, and a node
// record is QNODE_WORDS words: six packed pairs of Q_BITS grid indices (child 0 x y z, child 1
// x y z; q_hi << 16 | q_lo), then the two meta words. Each pair becomes two fp32 bounds (lo,
// then hi) through rt_q2f, exactly (no rounding), one per cycle into rt_box; the requests for
// the pairs are paced so that at most two are requested and not yet sent on (a two-word
// buffer takes every response as it arrives).
//
// Shared units: the ray setup, rt_box and the intersector own no arithmetic; one rt_fpu (one
// fp_add, fp_mul and fp_div) serves them all. The adder and multiplier belong to rt_box while
// a node record is fetched and tested (S_FETCH, S_BOXWAIT) and to the intersector otherwise;
// neither leaves work in flight when its result is taken, so the hand-over needs no draining.
// The divider is arbitrated: the ray setup first, then the intersector (1/det, and the
// watertight shear setup that runs beside the first node visits); the top tag bit routes
// each quotient back.
//
// Drive: connect two scene memories through the request/response ports (responses in order,
// any latency >= 1, always accepted: at most 14 requests are outstanding and every response
// is consumed the cycle it arrives). Memory contents must not change while rays are in flight.
// The ray stream is read in place: a ray starts as soon as ray_valid_i is high, its record must
// stay stable (as AXI-Stream requires) and it is taken (ray_ready_o) in the cycle its result is
// taken, so a queue in front holds the ray being traced in its head entry.
//
// Ray record (ray_data_i, LSB first): ox oy oz dx dy dz tmin tmax as 32-bit words holding the
// float in their low W bits, id[31:0], flags[7:0] (bit 0 any-hit).
// Result (hit_data_o, LSB first): id[31:0], flags[7:0] (HIT_FLAG_*: hit, stack overflow,
// invalid ray (no traversal: NaN/inf origin or direction, zero direction, NaN bound,
// tmax < tmin; checked in S_CHECK before the setup), step budget (the ray would have visited
// more than STEP_BUDGET node records, so a malformed scene cannot hold the core forever)),
// t, u, v (32-bit words, float in the low W bits; t = +inf, u = v = 0 on a miss),
// prim[31:0] (all ones on a miss), nodes[15:0], tris[15:0] (saturating step counts).
module rt_core #(
    parameter integer EXP_W       = 8,    // float exponent bits
    parameter integer MAN_W       = 23,   // float fraction bits
    parameter integer NODE_AW     = 21,   // node memory word-address bits
    parameter integer TRI_AW      = 21,   // triangle memory word-address bits
    parameter integer STACK_DEPTH = 32,   // traversal stack entries
    parameter integer ADD_STAGES  = 2,    // fp_add pipeline stages
    parameter integer MUL_STAGES  = 2,    // fp_mul pipeline stages
    parameter integer INTERSECTOR = 0,    // ISECT_MT (0): rt_tri, ISECT_WATERTIGHT (1): rt_tri_wt
    parameter integer TRI_RF      = 0,    // rt_tri's register file: 0 flip-flops, 1 block RAM
    parameter integer QBOX        = 0,    // 1: quantized node records (precision q16, fp32 only)
    parameter integer STEP_BUDGET = 65535, // node records one ray may visit (1..65535)
    // fp_div quotient bits per cycle: 2 for the narrow formats (fp16/fp20, the iCEBreaker's:
    // the second subtractor costs ~30 logic cells there), 1 for fp32 (~170 LUT4, more than
    // the ULX3S-12F has left)
    parameter integer DIV_BITS    = (MAN_W <= 13) ? 2 : 1
) (
    input  wire                 clk,
    input  wire                 rst,
    // ray stream in
    input  wire                 ray_valid_i,
    output wire                 ray_ready_o,
    input  wire [`RT_RAY_W-1:0] ray_data_i,
    // result stream out
    output wire                 hit_valid_o,
    input  wire                 hit_ready_i,
    output wire [`RT_HIT_W-1:0] hit_data_o,
    // node memory read port
    output wire                 node_req_valid_o,
    input  wire                 node_req_ready_i,
    output wire [NODE_AW-1:0]   node_req_addr_o,
    input  wire                 node_resp_valid_i,
    input  wire [31:0]          node_resp_data_i,
    // triangle memory read port
    output wire                 tri_req_valid_o,
    input  wire                 tri_req_ready_i,
    output wire [TRI_AW-1:0]    tri_req_addr_o,
    input  wire                 tri_resp_valid_i,
    input  wire [31:0]          tri_resp_data_i,
    // status
    output wire                 busy_o,         // a ray is in flight
    output wire                 node_visit_o,   // one-cycle pulse per node record fetched
    output wire                 tri_test_o,     // one-cycle pulse per triangle test
    // the record index of the closest hit (with hit_data_o; for the frame unit, docs/frame.md)
    output wire [META_INDEX_BITS-1:0] hit_rec_o
);
    `include "rt_protocol.vh"

    localparam integer W     = 1 + EXP_W + MAN_W;
    `include "rt_fpu_bus.vh"
    localparam integer IDX_W = META_INDEX_BITS;
    localparam integer SP_W  = $clog2(STACK_DEPTH + 1);
    localparam integer IS_MT = {24'd0, ISECT_MT};             // intersector codes
    localparam integer IS_WT = {24'd0, ISECT_WATERTIGHT};
    localparam [W-1:0] ONE     = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    localparam [W-1:0] POS_INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .EXP_MIN(4), .EXP_MAX(8), .MAN_MIN(4), .MAN_MAX(23))
        u_check ();
    generate
        if (STACK_DEPTH < 2) begin : g_bad_stack
            rtunit_param_error_rt_core_stack_depth_below_2 u_err();
        end
        if (NODE_AW > IDX_W + 4 || TRI_AW > IDX_W + 4) begin : g_bad_aw
            rtunit_param_error_rt_core_address_wider_than_index u_err();
        end
        if (QBOX != 0 && (QBOX != 1 || EXP_W != 8 || MAN_W != 23)) begin : g_bad_qbox
            rtunit_param_error_rt_core_qbox_needs_fp32 u_err();
        end
        if (INTERSECTOR != IS_MT && INTERSECTOR != IS_WT) begin : g_bad_isect
            rtunit_param_error_rt_core_unknown_intersector u_err();
        end
        if (STEP_BUDGET < 1 || STEP_BUDGET > 65535) begin : g_bad_budget
            rtunit_param_error_rt_core_step_budget_out_of_range u_err();
        end
    endgenerate

    // ---------------------------------------------------------------- states
    localparam [3:0] S_IDLE      = 4'd0,
                     S_SETUP     = 4'd1,   // 1/d_x, 1/d_y, 1/d_z
                     S_FETCH     = 4'd2,   // node record -> rt_box + metas
                     S_BOXWAIT   = 4'd3,
                     S_LEAF      = 4'd5,   // pick the next leaf to test (near, far)
                     S_TRI_FETCH = 4'd6,   // triangle record -> rt_tri + prim
                     S_TRI_WAIT  = 4'd7,
                     S_INNER     = 4'd8,
                     S_POP       = 4'd9,
                     S_POP_WAIT  = 4'd10,
                     S_DONE      = 4'd11,
                     S_CHECK     = 4'd12;  // invalid ray? then a miss without traversal
    reg [3:0] state_q;

    // ---------------------------------------------------------------- ray registers
    // The ray stays on ray_data_i (AXI-Stream: stable until taken) for its whole traversal: it
    // is taken (ray_ready_o) only together with its result, so only tbest needs a register.
    wire [W-1:0] ray_o [0:2];
    wire [W-1:0] ray_d [0:2];
    assign ray_o[0] = ray_data_i[8*RAY_OFF_OX +: W];
    assign ray_o[1] = ray_data_i[8*RAY_OFF_OY +: W];
    assign ray_o[2] = ray_data_i[8*RAY_OFF_OZ +: W];
    assign ray_d[0] = ray_data_i[8*RAY_OFF_DX +: W];
    assign ray_d[1] = ray_data_i[8*RAY_OFF_DY +: W];
    assign ray_d[2] = ray_data_i[8*RAY_OFF_DZ +: W];
    wire [W-1:0] ray_tmin    = ray_data_i[8*RAY_OFF_TMIN +: W];
    wire [W-1:0] ray_tmax    = ray_data_i[8*RAY_OFF_TMAX +: W];
    wire [31:0]  ray_id      = ray_data_i[8*RAY_OFF_ID +: 32];
    wire         ray_any_hit = |(ray_data_i[8*RAY_OFF_FLAGS +: 8] & RAY_FLAG_ANY_HIT);
    reg [W-1:0] inv_q [0:2];
    reg [W-1:0] tbest_q;
    reg         ray_start_q;            // first cycle of a ray
    // result
    reg         hit_q, overflow_q, invalid_q, budget_q;
    reg [W-1:0] res_t_q, res_u_q, res_v_q;
    reg [31:0]  res_prim_q;
    reg [IDX_W-1:0] res_rec_q;      // record of the closest hit (hit_rec_o)
    reg [15:0]  cnt_nodes_q, cnt_tris_q;
    // traversal
    reg [IDX_W-1:0] node_q;
    reg [3:0]       req_cnt_q, resp_cnt_q;
    reg [31:0]      meta_q [0:1];
    reg             box_hit_q [0:1];
    reg [W-1:0]     box_tn_q [0:1];
    reg             first1_q;               // child 1 is the nearer one
    reg             leaf_k_q;               // 0: nearer child's leaf, 1: farther's
    reg [IDX_W-1:0] tri_idx_q;
    reg [6:0]       tri_left_q;
    reg [31:0]      prim_q;
    reg [1:0]       axis_q;
    reg             div_busy_q;
    // stack
    reg [IDX_W+W-1:0] stack_mem [0:STACK_DEPTH-1];
    reg [IDX_W+W-1:0] stack_rd_q;
    reg [SP_W-1:0]    sp_q;

    // ---------------------------------------------------------------- shared units
    // client ports (rt_fpu_bus.vh): rt_box (bx_*), intersector (tr_*); the core's own 1/d
    // uses the divider
    wire [FQ_W-1:0] bx_q, tr_q;
    wire [FR_W-1:0] bx_r, tr_r;
    // unit side
    wire         u_add_ready, u_add_rvalid, u_mul_ready, u_mul_rvalid;
    wire [W-1:0] u_add_y, u_mul_y;
    wire [4:0]   u_add_rtag, u_mul_rtag;
    wire         div_in_ready, div_out_valid;
    wire [W-1:0] div_y;
    wire [1:0]   div_rtag;
    wire         box_owns  = (state_q == S_FETCH) || (state_q == S_BOXWAIT);
    wire core_div_done = div_out_valid && div_rtag[1];     // a 1/d quotient is back
    // the next 1/d starts in the cycle the previous quotient is taken (fp_div is ready then)
    wire [1:0]   div_axis  = core_div_done ? axis_q + 2'd1 : axis_q;
    wire         div_issue = (state_q == S_SETUP) && (!div_busy_q || core_div_done)
                             && (div_axis != 2'd3);
    reg  [W-1:0] d_sel;
    always @* begin
        case (div_axis)
            2'd0:    d_sel = ray_d[0];
            2'd1:    d_sel = ray_d[1];
            default: d_sel = ray_d[2];
        endcase
    end

    // the adder's and multiplier's client: the box unit while it owns them; the divider's the
    // ray setup (tag 2'b10) or the intersector. rt_fpu's port field by field (rt_fpu_port.vh:
    // add, mul, div at positions 0, 1, 2 of every field)
    wire [FQ_W-1:0] am_q = box_owns ? bx_q : tr_q;
    wire [3*(2*W+3)+12-1:0] fu_req = {
        div_issue ? 2'b10 : {1'b0, tr_q[FQ_DIV_TAG]},
        am_q[FQ_MUL_TAG +: 5], am_q[FQ_ADD_TAG +: 5],
        div_rtag[1] || tr_q[FQ_DIV_RR], am_q[FQ_MUL_RR], am_q[FQ_ADD_RR],
        2'b00, am_q[FQ_ADD_SUB],
        div_issue ? d_sel : tr_q[FQ_DIV_B +: W], am_q[FQ_MUL_B +: W], am_q[FQ_ADD_B +: W],
        div_issue ? ONE : tr_q[FQ_DIV_A +: W], am_q[FQ_MUL_A +: W], am_q[FQ_ADD_A +: W],
        div_issue || tr_q[FQ_DIV_V], am_q[FQ_MUL_V], am_q[FQ_ADD_V]};
    wire [3*(W+2)+12-1:0]   fu_rsp;
    assign {div_rtag, u_mul_rtag, u_add_rtag, div_y, u_mul_y, u_add_y, div_out_valid,
            u_mul_rvalid, u_add_rvalid, div_in_ready, u_mul_ready, u_add_ready} = fu_rsp;
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
             .DIV_BITS(DIV_BITS), .UNITS(3), .TAG_W(5), .DTAG_W(2)) u_fpu (
        .clk(clk), .rst(rst), .fq_i(fu_req), .fr_o(fu_rsp));
    wire tr_div_ready  = div_in_ready && !div_issue;
    wire tr_div_rvalid = div_out_valid && !div_rtag[1];
    assign bx_r = fr_pack(u_add_ready && box_owns, u_add_rvalid && box_owns, u_add_y, u_add_rtag,
                          u_mul_ready && box_owns, u_mul_rvalid && box_owns, u_mul_y, u_mul_rtag,
                          1'b0, 1'b0, div_y, 1'b0);
    assign tr_r = fr_pack(u_add_ready && !box_owns, u_add_rvalid && !box_owns, u_add_y,
                          u_add_rtag, u_mul_ready && !box_owns, u_mul_rvalid && !box_owns,
                          u_mul_y, u_mul_rtag, tr_div_ready, tr_div_rvalid, div_y, div_rtag[0]);
    // verilator lint_off UNUSEDSIGNAL
    wire unused_bx_div = &{1'b0, bx_q[FQ_W-1:FQ_DIV_V]};      // rt_box divides nothing
    // verilator lint_on UNUSEDSIGNAL

    // ---------------------------------------------------------------- node record layout
    localparam integer NREC   = (QBOX == 1) ? QNODE_WORDS : NODE_WORDS;    // words per node record
    localparam integer NHDR   = (QBOX == 1) ? QHEADER_WORDS : 0;          // scene header words
    localparam integer NBOUND = NREC - 2;                  // words before the two meta words
    localparam [3:0] NREC_4   = NREC[3:0];
    localparam [3:0] NBOUND_4 = NBOUND[3:0];
    localparam [3:0] NHDR_4   = NHDR[3:0];

    // ---------------------------------------------------------------- box unit
    wire         box_word_valid;
    wire [W-1:0] box_word;
    wire         box_word_ready;
    wire         hdr_done;            // the scene header is read (always, without QBOX)
    wire         qpace_ok;            // a packed bound pair may be requested
    generate
        if (QBOX == 1) begin : g_qbox
            // scene header, read during the ray setup: {E, m} per axis
            reg [31:0] hdr_q [0:2];
            always @(posedge clk) begin
                if (state_q == S_SETUP && node_resp_valid_i && resp_cnt_q < NHDR_4)
                    hdr_q[resp_cnt_q[1:0]] <= node_resp_data_i;
            end
            assign hdr_done = (resp_cnt_q == NHDR_4);
            // two-entry buffer of dequantized pairs {hi, lo}: a pair is converted as it arrives
            // (pair k of the record is axis k mod 3), so the box unit's operand comes from a
            // register, not from the converter
            wire [1:0] push_axis = (resp_cnt_q == 4'd0 || resp_cnt_q == 4'd3) ? 2'd0 :
                                   (resp_cnt_q == 4'd1 || resp_cnt_q == 4'd4) ? 2'd1 : 2'd2;
            wire [31:0]  hdr_sel = hdr_q[push_axis];
            wire [W-1:0] deq_lo, deq_hi;
            rt_q2f #(.EXP_W(EXP_W), .MAN_W(MAN_W), .Q_W(Q_BITS)) u_q2f_lo (
                .header_i(hdr_sel), .q_i(node_resp_data_i[15:0]), .y_o(deq_lo)
            );
            rt_q2f #(.EXP_W(EXP_W), .MAN_W(MAN_W), .Q_W(Q_BITS)) u_q2f_hi (
                .header_i(hdr_sel), .q_i(node_resp_data_i[31:16]), .y_o(deq_hi)
            );
            wire [2*W-1:0] deq = {deq_hi, deq_lo};
            reg [2*W-1:0] qb0_q, qb1_q;
            reg [1:0]  qcnt_q;
            reg        half_q;                // 0: send the lo bound of qb0, 1: the hi bound
            reg [2:0]  pop_q;                 // pairs sent on in this record
            wire       push   = (state_q == S_FETCH) && node_resp_valid_i && (resp_cnt_q < NBOUND_4);
            wire       send   = box_word_valid && box_word_ready;
            wire       pop    = send && half_q;
            always @(posedge clk) begin
                if (rst || !box_owns) begin
                    qcnt_q <= 2'd0;
                    half_q <= 1'b0;
                    pop_q  <= 3'd0;
                end else begin
                    if (send) half_q <= !half_q;
                    if (pop) pop_q <= pop_q + 3'd1;
                    case ({push, pop})
                        2'b10: qcnt_q <= qcnt_q + 2'd1;
                        2'b01: qcnt_q <= qcnt_q - 2'd1;
                        default: qcnt_q <= qcnt_q;
                    endcase
                end
                // data: a push lands in the first free slot after a pop's shift
                if (pop) qb0_q <= (qcnt_q == 2'd2) ? qb1_q : deq;
                if (push) begin
                    if (qcnt_q == 2'd0 || (qcnt_q == 2'd1 && pop)) qb0_q <= deq;
                    else                                           qb1_q <= deq;
                end
            end
            assign box_word = half_q ? qb0_q[2*W-1:W] : qb0_q[W-1:0];
            assign box_word_valid = box_owns && (qcnt_q != 2'd0);
            // pairs requested but not yet sent on: at most two (the buffer's size)
            assign qpace_ok = (req_cnt_q >= NBOUND_4) || ((req_cnt_q - {1'b0, pop_q}) < 4'd2);
        end else begin : g_fbox
            assign hdr_done       = 1'b1;
            assign qpace_ok       = 1'b1;
            assign box_word_valid = (state_q == S_FETCH) && node_resp_valid_i && (resp_cnt_q < NBOUND_4);
            assign box_word       = node_resp_data_i[W-1:0];
        end
    endgenerate

    wire         box_res_valid, box_hit0, box_hit1;
    wire [W-1:0] box_tn0, box_tn1;
    rt_box #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_box (
        .clk(clk), .rst(rst),
        .ray_i({tbest_q, ray_tmin, inv_q[2], inv_q[1], inv_q[0], ray_o[2], ray_o[1], ray_o[0]}),
        .word_valid_i(box_word_valid), .word_ready_o(box_word_ready), .word_i(box_word),
        .res_valid_o(box_res_valid), .res_ready_i(state_q == S_BOXWAIT),
        .res_o({box_tn1, box_tn0, box_hit1, box_hit0}),
        .fpu_q_o(bx_q), .fpu_r_i(bx_r)
    );

    // ---------------------------------------------------------------- triangle unit
    // the record's float words go to the intersector; the last word is the primitive id
    localparam integer TRI_PRIM   = TRI_WORDS - 1;
    localparam [3:0]   TRI_PRIM_4 = TRI_PRIM[3:0];
    wire         tri_word_valid = (state_q == S_TRI_FETCH) && tri_resp_valid_i && (resp_cnt_q < TRI_PRIM_4);
    wire         tri_word_ready;
    wire         tri_res_valid, tri_res_hit;
    wire [W-1:0] tri_t, tri_u, tri_v;
    wire [8*W-1:0] tri_ray = {tbest_q, ray_tmin, ray_d[2], ray_d[1], ray_d[0],
                              ray_o[2], ray_o[1], ray_o[0]};
    generate
        if (INTERSECTOR == IS_WT) begin : g_wt
            rt_tri_wt #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_tri (
                .clk(clk), .rst(rst),
                .ray_start_i(ray_start_q),
                .ray_i(tri_ray),
                .word_valid_i(tri_word_valid), .word_ready_o(tri_word_ready),
                .word_i(tri_resp_data_i[W-1:0]),
                .res_valid_o(tri_res_valid), .res_ready_i(state_q == S_TRI_WAIT),
                .res_o({tri_v, tri_u, tri_t, tri_res_hit}),
                .fpu_q_o(tr_q), .fpu_r_i(tr_r)
            );
        end else begin : g_mt
            rt_tri #(.EXP_W(EXP_W), .MAN_W(MAN_W), .RF_STYLE(TRI_RF)) u_tri (
                .clk(clk), .rst(rst),
                .ray_start_i(ray_start_q),
                .ray_i(tri_ray),
                .word_valid_i(tri_word_valid), .word_ready_o(tri_word_ready),
                .word_i(tri_resp_data_i[W-1:0]),
                .res_valid_o(tri_res_valid), .res_ready_i(state_q == S_TRI_WAIT),
                .res_o({tri_v, tri_u, tri_t, tri_res_hit}),
                .fpu_q_o(tr_q), .fpu_r_i(tr_r)
            );
        end
    endgenerate

    // ---------------------------------------------------------------- ray validity
    // Invalid (a miss flagged HIT_FLAG_INVALID, no node visited): a NaN or infinite origin or
    // direction component (exponent field all ones), a zero direction (every exponent field
    // zero: DAZ reads subnormals as zero), or bounds that are not ordered tmin <= tmax: in
    // S_CHECK u_cmp_pop compares tbest (= tmax) with tmin, and tmax < tmin or an unordered
    // pair (a NaN bound) is invalid.
    wire ray_bad_f;
    rt_ray_check #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ray_check (
        .ray_i(ray_data_i), .bad_o(ray_bad_f)
    );

    // ---------------------------------------------------------------- comparators
    wire tn1_lt_tn0, tbest_lt_entry, pop_unord;
    wire [W-1:0] pop_cmp_b = (state_q == S_CHECK) ? ray_tmin : stack_rd_q[W-1:0];
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_order (
        .a_i(box_tn1), .b_i(box_tn0), .lt_o(tn1_lt_tn0), .eq_o(), .unord_o()
    );
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_pop (
        .a_i(tbest_q), .b_i(pop_cmp_b), .lt_o(tbest_lt_entry), .eq_o(), .unord_o(pop_unord)
    );

    // ---------------------------------------------------------------- meta decode
    // verilator lint_off UNUSEDSIGNAL
    function is_leaf;
        input [31:0] m;
        is_leaf = m[META_LEAF_BIT];
    endfunction
    function [6:0] leaf_count;
        input [31:0] m;
        leaf_count = m[META_COUNT_LSB +: 7];
    endfunction
    // verilator lint_on UNUSEDSIGNAL

    wire        near_c = first1_q;                  // index of the nearer child
    wire [31:0] m_near = meta_q[near_c];
    wire [31:0] m_far  = meta_q[~near_c];
    wire        h_near = box_hit_q[near_c];
    wire        h_far  = box_hit_q[~near_c];
    wire [31:0] m_leaf = leaf_k_q ? m_far : m_near;
    wire        h_leaf = leaf_k_q ? h_far : h_near;
    wire        in_near = h_near && !is_leaf(m_near);
    wire        in_far  = h_far && !is_leaf(m_far);

    // ---------------------------------------------------------------- memory requests
    localparam [3:0] TRI_WORDS_4  = TRI_WORDS[3:0];
    wire [NODE_AW-1:0] node_base = node_q[NODE_AW-1:0] * NREC_4 + {{(NODE_AW-4){1'b0}}, NHDR_4};
    wire [TRI_AW-1:0]  tri_base  = tri_idx_q[TRI_AW-1:0] * TRI_WORDS_4;
    // S_SETUP reads the scene header (QBOX), S_FETCH the node record
    wire hdr_req = (state_q == S_SETUP) && (req_cnt_q != NHDR_4);
    assign node_req_valid_o = hdr_req || ((state_q == S_FETCH) && (req_cnt_q < NREC_4) && qpace_ok);
    assign node_req_addr_o  = hdr_req ? {{(NODE_AW-4){1'b0}}, req_cnt_q}
                                      : node_base + {{(NODE_AW-4){1'b0}}, req_cnt_q};
    assign tri_req_valid_o  = (state_q == S_TRI_FETCH) && (req_cnt_q < TRI_WORDS_4);
    assign tri_req_addr_o   = tri_base + {{(TRI_AW-4){1'b0}}, req_cnt_q};
    wire node_req_fire = node_req_valid_o && node_req_ready_i;
    wire tri_req_fire  = tri_req_valid_o && tri_req_ready_i;

    // ---------------------------------------------------------------- control
    localparam [15:0] BUDGET_16 = STEP_BUDGET[15:0];
    wire at_budget = (cnt_nodes_q == BUDGET_16);   // the next fetch would exceed the budget
    wire ray_bad   = ray_bad_f || tbest_lt_entry || pop_unord;   // in S_CHECK: !(tmin <= tmax)
    always @(posedge clk) begin
        if (rst) ray_start_q <= 1'b0;
        else     ray_start_q <= (state_q == S_CHECK) && !ray_bad;
    end

    always @(posedge clk) begin
        if (rst) begin
            state_q    <= S_IDLE;
            div_busy_q <= 1'b0;
            sp_q       <= {SP_W{1'b0}};
            req_cnt_q  <= 4'd0;
            resp_cnt_q <= 4'd0;
        end else begin
            case (state_q)
                S_IDLE: begin
                    if (ray_valid_i) begin
                        tbest_q     <= ray_tmax;
                        hit_q       <= 1'b0;
                        overflow_q  <= 1'b0;
                        invalid_q   <= 1'b0;
                        budget_q    <= 1'b0;
                        res_t_q     <= POS_INF;
                        res_u_q     <= {W{1'b0}};
                        res_v_q     <= {W{1'b0}};
                        res_prim_q  <= 32'hFFFF_FFFF;
                        cnt_nodes_q <= 16'd0;
                        cnt_tris_q  <= 16'd0;
                        axis_q      <= 2'd0;
                        div_busy_q  <= 1'b0;
                        sp_q        <= {SP_W{1'b0}};
                        node_q      <= {IDX_W{1'b0}};
                        req_cnt_q   <= 4'd0;
                        resp_cnt_q  <= 4'd0;
                        state_q     <= S_CHECK;
                    end
                end
                S_CHECK: begin
                    invalid_q <= ray_bad;
                    state_q   <= ray_bad ? S_DONE : S_SETUP;
                end
                S_SETUP: begin
                    if (node_req_fire) req_cnt_q <= req_cnt_q + 4'd1;        // header (QBOX)
                    if (node_resp_valid_i) resp_cnt_q <= resp_cnt_q + 4'd1;
                    if (core_div_done) begin
                        if (axis_q == 2'd0) inv_q[0] <= div_y;
                        if (axis_q == 2'd1) inv_q[1] <= div_y;
                        if (axis_q == 2'd2) inv_q[2] <= div_y;
                        axis_q        <= axis_q + 2'd1;
                    end
                    if (core_div_done || (div_issue && div_in_ready))
                        div_busy_q <= div_issue && div_in_ready;
                    // 1/d done (axis 3, or the third quotient now) and the header read
                    if ((axis_q == 2'd3 || (axis_q == 2'd2 && core_div_done)) && hdr_done) begin
                        state_q    <= S_FETCH;
                        req_cnt_q  <= 4'd0;
                        resp_cnt_q <= 4'd0;
                        cnt_nodes_q <= 16'd1;
                    end
                end
                S_FETCH: begin
                    if (node_req_fire) req_cnt_q <= req_cnt_q + 4'd1;
                    if (node_resp_valid_i) begin
                        resp_cnt_q <= resp_cnt_q + 4'd1;
                        if (resp_cnt_q == NBOUND_4) meta_q[0] <= node_resp_data_i;
                        if (resp_cnt_q == NBOUND_4 + 4'd1) begin
                            meta_q[1] <= node_resp_data_i;
                            state_q   <= S_BOXWAIT;
                        end
                    end
                end
                S_BOXWAIT: begin
                    if (box_res_valid) begin
                        box_hit_q[0] <= box_hit0 && (!is_leaf(meta_q[0]) || leaf_count(meta_q[0]) != 7'd0);
                        box_hit_q[1] <= box_hit1 && (!is_leaf(meta_q[1]) || leaf_count(meta_q[1]) != 7'd0);
                        box_tn_q[0]  <= box_tn0;
                        box_tn_q[1]  <= box_tn1;
                        // the nearer child, from rt_box's result registers
                        first1_q     <= tn1_lt_tn0;
                        leaf_k_q     <= 1'b0;
                        state_q      <= S_LEAF;
                    end
                end
                S_LEAF: begin
                    if (h_leaf && is_leaf(m_leaf)) begin
                        tri_idx_q  <= m_leaf[IDX_W-1:0];
                        tri_left_q <= leaf_count(m_leaf);
                        req_cnt_q  <= 4'd0;
                        resp_cnt_q <= 4'd0;
                        state_q    <= S_TRI_FETCH;
                        if (cnt_tris_q != 16'hFFFF) cnt_tris_q <= cnt_tris_q + 16'd1;
                    end else if (leaf_k_q) begin
                        state_q <= S_INNER;
                    end else begin
                        leaf_k_q <= 1'b1;
                    end
                end
                S_TRI_FETCH: begin
                    if (tri_req_fire) req_cnt_q <= req_cnt_q + 4'd1;
                    if (tri_resp_valid_i) begin
                        resp_cnt_q <= resp_cnt_q + 4'd1;
                        if (resp_cnt_q == TRI_PRIM_4) begin
                            prim_q  <= tri_resp_data_i;
                            state_q <= S_TRI_WAIT;
                        end
                    end
                end
                S_TRI_WAIT: begin
                    if (tri_res_valid) begin
                        if (tri_res_hit) begin
                            hit_q      <= 1'b1;
                            tbest_q    <= tri_t;
                            res_t_q    <= tri_t;
                            res_u_q    <= tri_u;
                            res_v_q    <= tri_v;
                            res_prim_q <= prim_q;
                            res_rec_q  <= tri_idx_q;
                        end
                        if (tri_res_hit && ray_any_hit) begin
                            state_q <= S_DONE;
                        end else if (tri_left_q > 7'd1) begin
                            tri_left_q <= tri_left_q - 7'd1;
                            tri_idx_q  <= tri_idx_q + {{(IDX_W-1){1'b0}}, 1'b1};
                            req_cnt_q  <= 4'd0;
                            resp_cnt_q <= 4'd0;
                            state_q    <= S_TRI_FETCH;
                            if (cnt_tris_q != 16'hFFFF) cnt_tris_q <= cnt_tris_q + 16'd1;
                        end else if (leaf_k_q) begin
                            state_q <= S_INNER;
                        end else begin
                            leaf_k_q <= 1'b1;
                            state_q  <= S_LEAF;
                        end
                    end
                end
                S_INNER: begin
                    if (in_near || in_far) begin
                        node_q     <= in_near ? m_near[IDX_W-1:0] : m_far[IDX_W-1:0];
                        req_cnt_q  <= 4'd0;
                        resp_cnt_q <= 4'd0;
                        state_q    <= at_budget ? S_DONE : S_FETCH;
                        budget_q   <= at_budget;
                        if (!at_budget) cnt_nodes_q <= cnt_nodes_q + 16'd1;
                        if (in_near && in_far) begin
                            if (sp_q == STACK_DEPTH[SP_W-1:0]) overflow_q <= 1'b1;
                            else sp_q <= sp_q + {{(SP_W-1){1'b0}}, 1'b1};
                        end
                    end else begin
                        state_q <= S_POP;
                    end
                end
                S_POP: begin
                    if (sp_q == {SP_W{1'b0}}) begin
                        state_q <= S_DONE;
                    end else begin
                        sp_q    <= sp_q - {{(SP_W-1){1'b0}}, 1'b1};
                        state_q <= S_POP_WAIT;
                    end
                end
                S_POP_WAIT: begin
                    if (tbest_lt_entry) begin
                        state_q <= S_POP;
                    end else begin
                        node_q     <= stack_rd_q[W +: IDX_W];
                        req_cnt_q  <= 4'd0;
                        resp_cnt_q <= 4'd0;
                        state_q    <= at_budget ? S_DONE : S_FETCH;
                        budget_q   <= at_budget;
                        if (!at_budget) cnt_nodes_q <= cnt_nodes_q + 16'd1;
                    end
                end
                default: begin // S_DONE
                    if (hit_ready_i) state_q <= S_IDLE;
                end
            endcase
        end
    end

    // stack memory: one write (push) and one registered read (pop) port
    wire push = (state_q == S_INNER) && in_near && in_far && (sp_q != STACK_DEPTH[SP_W-1:0]);
    wire [SP_W-1:0] sp_dec = sp_q - {{(SP_W-1){1'b0}}, 1'b1};
    always @(posedge clk) begin
        if (push) stack_mem[sp_q[$clog2(STACK_DEPTH)-1:0]] <= {m_far[IDX_W-1:0], box_tn_q[~near_c]};
        if (state_q == S_POP) stack_rd_q <= stack_mem[sp_dec[$clog2(STACK_DEPTH)-1:0]];
    end

    // rt_box and rt_tri take a word on every cycle of a fetch (their headers guarantee it while
    // no result is pending), which is what lets memory responses arrive without backpressure.
    // Node indices above the memory's address range and the borrow of sp_dec are never used.
    // verilator lint_off UNUSEDSIGNAL
    // (ray_start_q only drives the watertight intersector)
    wire unused_ok = &{1'b0, box_word_ready, tri_word_ready, node_q, sp_dec, ray_start_q,
                        ray_data_i};
    // verilator lint_on UNUSEDSIGNAL

    // ---------------------------------------------------------------- outputs
    assign ray_ready_o  = (state_q == S_DONE) && hit_ready_i;   // ray and result leave together
    assign hit_valid_o  = (state_q == S_DONE);
    rt_hit_pack #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_hit_pack (
        .id_i(ray_id), .flags_i({budget_q, invalid_q, overflow_q, hit_q}),
        .tuv_i({res_v_q, res_u_q, res_t_q}), .prim_i(res_prim_q), .nodes_i(cnt_nodes_q),
        .tris_i(cnt_tris_q), .hit_o(hit_data_o)
    );
    assign busy_o       = (state_q != S_IDLE);
    assign hit_rec_o    = res_rec_q;
    assign node_visit_o = node_req_fire && (req_cnt_q == 4'd0) && (state_q == S_FETCH);
    assign tri_test_o   = tri_req_fire && (req_cnt_q == 4'd0);
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
