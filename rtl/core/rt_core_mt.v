`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// verilator lint_off PINCONNECTEMPTY
// (unused outputs of the comparators are left open on purpose)
// rt_core_mt: BVH traversal with many rays in flight (docs/architecture.md "Many rays in
// flight").
//
// Same streams as rt_core: ray records in (ray_data_i, RAY_BYTES*8 bits, the rt_core layout),
// one HIT record per ray out (hit_data_o, HIT_BYTES*8 bits) - in any order, by id. Up to N_CTX
// rays are in flight, each in a context (ray, 1/d, d or the shear constants, tbest, result,
// counters, its own stack of STACK_DEPTH (node, tn) entries). Every context has at most one
// operation outstanding and runs exactly the golden traversal (docs/architecture.md
// "Traversal"), so each ray's result is rt_core's; only the interleaving changes:
//   ray in -> free context -> rt_setup (validity, 1/d; watertight also Sx Sy; fp_div_pipe) ->
//   NODE queue -> node record port -> rt_box_pipe -> event: order the children; a hit leaf
//   -> LEAF queue (the nearer leaf first, the second one after it), a hit inner child ->
//   push the farther (both hit) and descend (NODE queue, STEP_BUDGET checked), nothing ->
//   POP queue;
//   LEAF queue -> the leaf's triangles issued back to back on the triangle record port ->
//   the triangle unit (t, u, v and every hit condition but t < tbest) -> event: retire in
//   record order (t < tbest with the tbest of the earlier ones, count, any-hit ends the ray;
//   later results of that leaf are dropped uncounted); after the last: the second leaf,
//   the descent into the inner child, or a pop;
//   POP queue -> stack read (block RAM, registered) -> event: empty stack ends the ray, an
//   entry with tbest < tn is dropped (back to the POP queue), else descend;
//   a finished context -> FIN queue -> hit_data_o, then back to the free list.
// Four events are handled per cycle, one of each kind (a box result, a triangle result, a
// pop, a finished setup), each on its own context, so no unit ever waits for them. INVALID
// rays leave after rt_setup with 0 node visits; BUDGET and OVERFLOW exactly as rt_core.
//
// Context state (for Fmax and area): every wide field group sits in a ctx_ram (distributed
// RAM, one write port, a copy per read port) written by exactly one event: the ray at
// accept, rt_setup's 1/d and shear constants, the accepted hit, a box result's leaves and
// inner child, a pop's entry, and the node and triangle counters (read-modify-written where
// they count: a node fetch, a counted triangle). tbest is the hit's t once the ray has a hit
// and its tmax before; the next node's record is the root, the box result's inner child or
// the popped entry (nsrc_q). Only one-bit flags and sp are flip-flops. Registers cut the
// long paths: the node request, the node and triangle responses with the ray's fields read
// for them (pipe_reg), the units' results, and the events' queue pushes (one cycle late).
//
// Folding (BOX_FOLD, TRI_FOLD; fp_lanes FOLD): a unit folded by F runs each of its layers on
// ceil(lanes / F) operators and takes an operation per F cycles at most, with the same
// arithmetic. A triangle unit busy a fraction of the time (the ULX3S-85F's, TRI_FOLD = 3)
// then costs about a third of the adders and multipliers for a few more cycles per ray.
//
// Intersector (INTERSECTOR, a generate switch): ISECT_WATERTIGHT runs rt_tri_wt_pipe on the
// record words p0 p1 p2 with the shear constants kx ky kz Sx Sy (Sz = 1/d_kz) of rt_setup;
// ISECT_MT runs rt_tri_pipe (Moller-Trumbore, rt_core's rt_tri bit for bit) on the words
// p0 e1 e2 n with the ray direction, which the context copies at accept (rt_setup then
// divides only 1/d). The primitive id is the record's last word in both.
//
// Quantized boxes (QBOX = 1, precision q16): a node record is QNODE_WORDS words (six packed
// pairs of grid indices, then the metas); twelve rt_q2f turn the pairs into the fp32 bounds
// with the scene header words of node_hdr_i (the memory's hdr_o), exactly, on the way from
// the memory's output register into rt_box_pipe.
//
// Drive: ray and hit streams are valid/ready (ray_ready_o is high when the ray gets a
// context; the ray is copied, so its queue drains at once). The record ports are those of
// rt_rec_bram (docs/architecture.md "Scene memory"): responses in any order, with the
// request's tag; this core takes a response only when its unit takes it (resp_ready_o).
// Memory contents must not change while busy_o is high. Status: node_visit_o pulses per node
// record requested, tri_test_o per triangle test counted in a result; setup_busy_o,
// box_busy_o, tri_busy_o are high in cycles the divider, the box unit and the triangle unit
// take an operation (utilization).
// REC_IW > 0 (the frame unit, docs/frame.md): the triangle requests' tags carry the record
// index's low REC_IW bits (the memory echoes them), they ride through the triangle unit, and
// hit_rec_o, beside hit_data_o, is the closest hit's record index (rt_core's hit_rec_o).
// REC_IW = 0 builds the core as without it.
module rt_core_mt #(
    parameter integer EXP_W       = 8,     // float exponent bits
    parameter integer MAN_W       = 23,    // float fraction bits
    parameter integer N_CTX       = 32,    // rays in flight (power of two, 4..256)
    parameter integer STACK_DEPTH = 32,    // traversal stack entries per context (power of two)
    parameter integer ADD_STAGES  = 2,     // fp_add pipeline stages
    parameter integer MUL_STAGES  = 2,     // fp_mul pipeline stages
    parameter integer BOX_FOLD    = 1,     // rt_box_pipe FOLD: a node per BOX_FOLD cycles
    parameter integer TRI_FOLD    = 1,     // triangle unit FOLD: a test per TRI_FOLD cycles
    parameter integer DIV_ROWS    = 1,     // fp_div_pipe quotient bits per stage
    parameter integer INTERSECTOR = 1,     // ISECT_WATERTIGHT or ISECT_MT (see below)
    parameter integer QBOX        = 0,     // 1: quantized node records (q16; fp32 only)
    parameter integer STEP_BUDGET = 65535, // node records one ray may visit (1..65535)
    parameter integer RAY_W       = `RT_RAY_W,   // RAY_BYTES * 8
    parameter integer HIT_W       = `RT_HIT_W,   // HIT_BYTES * 8
    parameter integer NREC_W      = 448,   // NODE_WORDS * 32 (QBOX: QNODE_WORDS * 32)
    parameter integer TREC_W      = 416,   // TRI_WORDS * 32
    parameter integer IDX_W       = 24,    // record index bits (META_INDEX_BITS)
    parameter integer REC_IW      = 0      // low bits of the hit triangle's record index
                                           // reported on hit_rec_o (0: none; the frame unit)
) (
    input  wire                 clk,
    input  wire                 rst,
    // ray stream in
    input  wire                 ray_valid_i,
    output wire                 ray_ready_o,
    input  wire [RAY_W-1:0]     ray_data_i,
    // result stream out
    output wire                 hit_valid_o,
    input  wire                 hit_ready_i,
    output wire [HIT_W-1:0]     hit_data_o,
    output wire [IDX_W-1:0]     hit_rec_o,      // record index of the closest hit (REC_IW
                                                // low bits; 0 without a hit or REC_IW = 0)
    // node record port
    output wire                 node_req_valid_o,
    input  wire                 node_req_ready_i,
    output wire [IDX_W-1:0]     node_req_index_o,
    output wire [CW-1:0]        node_req_tag_o,
    input  wire                 node_resp_valid_i,
    output wire                 node_resp_ready_o,
    input  wire [NREC_W-1:0]    node_resp_data_i,
    input  wire [CW-1:0]        node_resp_tag_i,
    input  wire [QHEADER_WORDS*32-1:0] node_hdr_i,  // q16 scene header (QBOX; else unused)
    // triangle record port
    output wire                 tri_req_valid_o,
    input  wire                 tri_req_ready_i,
    output wire [IDX_W-1:0]     tri_req_index_o,
    output wire [TTW-1:0]       tri_req_tag_o,
    input  wire                 tri_resp_valid_i,
    output wire                 tri_resp_ready_o,
    input  wire [TREC_W-1:0]    tri_resp_data_i,
    input  wire [TTW-1:0]       tri_resp_tag_i,
    // status
    output wire                 busy_o,
    output wire                 node_visit_o,
    output wire                 tri_test_o,
    output wire                 setup_busy_o,
    output wire                 box_busy_o,
    output wire                 tri_busy_o
);
    `include "rt_protocol.vh"

    localparam integer CW    = (N_CTX > 1) ? $clog2(N_CTX) : 1;
    localparam integer W     = 1 + EXP_W + MAN_W;
    localparam integer SA    = (STACK_DEPTH > 1) ? $clog2(STACK_DEPTH) : 1;
    localparam integer SP_W  = SA + 1;
    localparam integer IS_WT = {24'd0, ISECT_WATERTIGHT};
    localparam integer IS_MT = {24'd0, ISECT_MT};
    localparam [W-1:0] POS_INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    localparam [15:0]  BUDGET_16 = STEP_BUDGET[15:0];
    localparam integer CNT_W = META_COUNT_BITS;
    localparam integer NREC_WORDS = (QBOX == 1) ? QNODE_WORDS : NODE_WORDS;
    localparam integer META_W0    = NREC_WORDS - 2;            // word of meta0 (meta1 next)
    // triangle tags: to the memory {record bits, last, context}; through the triangle unit
    // {record bits, prim, last, context}
    localparam integer TTW   = CW + 1 + REC_IW;
    localparam integer TUW   = CW + 33 + REC_IW;

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .EXP_MAX(8), .MAN_MAX(23),
               .COUNTS_OK(BOX_FOLD >= 1 && TRI_FOLD >= 1 && ADD_STAGES >= 1 && MUL_STAGES >= 1
                          && DIV_ROWS >= 1)) u_check ();
    generate
        if (N_CTX < 4 || N_CTX > 256 || (1 << CW) != N_CTX) begin : g_bad_ctx
            rtunit_param_error_rt_core_mt_n_ctx_power_of_two_4_to_256 u_err();
        end
        if (STACK_DEPTH < 2 || (1 << SA) != STACK_DEPTH) begin : g_bad_stack
            rtunit_param_error_rt_core_mt_stack_depth_power_of_two u_err();
        end
        if (INTERSECTOR != IS_MT && INTERSECTOR != IS_WT) begin : g_bad_isect
            rtunit_param_error_rt_core_mt_intersector u_err();
        end
        if (QBOX != 0 && (QBOX != 1 || EXP_W != 8 || MAN_W != 23)) begin : g_bad_qbox
            rtunit_param_error_rt_core_mt_qbox_needs_fp32 u_err();
        end
        if (STEP_BUDGET < 1 || STEP_BUDGET > 65535) begin : g_bad_budget
            rtunit_param_error_rt_core_mt_step_budget_out_of_range u_err();
        end
        if (REC_IW < 0 || REC_IW > IDX_W) begin : g_bad_rec_iw
            rtunit_param_error_rt_core_mt_rec_iw u_err();
        end
        if (RAY_W != RAY_BYTES * 8 || HIT_W != HIT_BYTES * 8 || NREC_W != NREC_WORDS * 32
            || TREC_W != TRI_WORDS * 32 || IDX_W != META_INDEX_BITS) begin : g_bad_w
            rtunit_param_error_rt_core_mt_widths_differ_from_protocol u_err();
        end
    endgenerate

    // ---------------------------------------------------------------- contexts
    // The wide per-context fields live in ctx_ram memories (distributed RAM), grouped by
    // their one writer so that each memory has a single write port: the ray (at accept),
    // rt_setup's results, the accepted hit (t, u, v, prim), a box result's leaves and inner
    // child, a pop's record, and the node / triangle counters (read-modify-written where
    // they count). Only one-bit flags and the stack pointer, which several events write,
    // are flip-flops. The tbest of a context is its hit t once it has a hit, else its tmax;
    // its node count the number of its node fetches (each descent and the root is one).
    reg [3:0]       flags_q  [0:N_CTX-1];       // {budget, invalid, overflow, hit}
    reg             any_q    [0:N_CTX-1];       // any-hit ray
    reg             done_q   [0:N_CTX-1];       // any-hit ended it during a leaf
    reg             l2_q     [0:N_CTX-1];       // a second leaf waits
    reg             sec_q    [0:N_CTX-1];       // the LEAF queue tests the second leaf
    reg             cd_q     [0:N_CTX-1];       // after the leaves: descend (1) or pop (0)
    reg             nfresh_q [0:N_CTX-1];       // no node fetched yet (count 0)
    reg             tfresh_q [0:N_CTX-1];       // no triangle counted yet (count 0)
    reg             bud_q    [0:N_CTX-1];       // node count == STEP_BUDGET
    reg [1:0]       nsrc_q   [0:N_CTX-1];       // where the next node fetch's record is
    reg [SP_W-1:0]  sp_q     [0:N_CTX-1];
    localparam [1:0] SRC_ROOT = 2'd0, SRC_CN = 2'd1, SRC_POP = 2'd2;
    // stacks: one block RAM, entry {node, tn} at {ctx, sp}
    reg [IDX_W+W-1:0] stack_mem [0:N_CTX*STACK_DEPTH-1];

    // ---------------------------------------------------------------- queues
    wire          free_valid, nq_valid, lq_valid, pq_valid, fq_valid;
    wire [CW-1:0] free_head, nq_head, lq_head, pq_head, fq_head;
    wire          free_pop, nq_pop, lq_pop, pq_pop, fq_pop;
    wire [CW:0]   free_count;
    // Four event lanes run in parallel every cycle (0 box result, 1 triangle result, 2 pop,
    // 3 finished setup), each on its own context; lane j moves context ev_c[j] to ev_dest[j].
    // The moves are registered (qn_q .. qc_q) and enter the queues one cycle later.
    localparam integer NL = 4;
    localparam [2:0] D_NONE = 3'd0, D_NODE = 3'd1, D_LEAF = 3'd2, D_POP = 3'd3, D_FIN = 3'd4;
    reg  [CW-1:0]    ev_c    [0:NL-1];
    reg  [2:0]       ev_dest [0:NL-1];
    reg              ev_desc [0:NL-1];           // a descent (budget checked)
    wire [NL-1:0]    ev_budget;                  // ... that would exceed STEP_BUDGET
    wire [NL-1:0]    to_node, to_leaf, to_pop, to_fin;
    wire [NL*CW-1:0] ev_cs;
    reg  [NL-1:0]    qn_q, ql_q, qp_q, qf_q;
    reg  [NL*CW-1:0] qc_q;
    genvar gl;
    generate
        for (gl = 0; gl < NL; gl = gl + 1) begin : g_lane
            assign ev_budget[gl] = ev_desc[gl] && bud_q[ev_c[gl]];
            assign to_node[gl] = (ev_desc[gl] && !ev_budget[gl]) || ev_dest[gl] == D_NODE;
            assign to_leaf[gl] = (ev_dest[gl] == D_LEAF);
            assign to_pop[gl]  = (ev_dest[gl] == D_POP);
            assign to_fin[gl]  = ev_budget[gl] || ev_dest[gl] == D_FIN;
            assign ev_cs[CW*gl +: CW] = ev_c[gl];
        end
    endgenerate
    always @(posedge clk) begin
        if (rst) begin
            qn_q <= {NL{1'b0}};
            ql_q <= {NL{1'b0}};
            qp_q <= {NL{1'b0}};
            qf_q <= {NL{1'b0}};
        end else begin
            qn_q <= to_node;
            ql_q <= to_leaf;
            qp_q <= to_pop;
            qf_q <= to_fin;
        end
        qc_q <= ev_cs;
    end

    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .INIT_FULL(1)) u_free (
        .clk(clk), .rst(rst), .in_valid_i(fq_pop), .in_ready_o(), .in_data_i(fq_head),
        .out_valid_o(free_valid), .out_ready_i(free_pop), .out_data_o(free_head),
        .count_o(free_count));
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_nodeq (
        .clk(clk), .rst(rst), .in_valid_i(qn_q), .in_ready_o(), .in_data_i(qc_q),
        .out_valid_o(nq_valid), .out_ready_i(nq_pop), .out_data_o(nq_head), .count_o());
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_leafq (
        .clk(clk), .rst(rst), .in_valid_i(ql_q), .in_ready_o(), .in_data_i(qc_q),
        .out_valid_o(lq_valid), .out_ready_i(lq_pop), .out_data_o(lq_head), .count_o());
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_popq (
        .clk(clk), .rst(rst), .in_valid_i(qp_q), .in_ready_o(), .in_data_i(qc_q),
        .out_valid_o(pq_valid), .out_ready_i(pq_pop), .out_data_o(pq_head), .count_o());
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_finq (
        .clk(clk), .rst(rst), .in_valid_i(qf_q), .in_ready_o(), .in_data_i(qc_q),
        .out_valid_o(fq_valid), .out_ready_i(fq_pop), .out_data_o(fq_head), .count_o());

    // ---------------------------------------------------------------- ray in, setup
    wire          su_in_ready, su_valid, su_invalid;
    wire [CW-1:0] su_c;
    wire [W-1:0]  su_ix, su_iy, su_iz, su_sx, su_sy;
    wire [1:0]    su_kx, su_ky, su_kz;
    wire          accept = ray_valid_i && free_valid && su_in_ready;
    assign ray_ready_o = free_valid && su_in_ready;
    assign free_pop    = accept;
    rt_setup #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CW(CW), .DIV_ROWS(DIV_ROWS),
               .INTERSECTOR(INTERSECTOR), .RAY_W(RAY_W)) u_setup (
        .clk(clk), .rst(rst),
        .in_valid_i(ray_valid_i && free_valid), .in_ready_o(su_in_ready),
        .ray_i(ray_data_i), .ctx_i(free_head),
        .out_valid_o(su_valid), .out_ready_i(1'b1), .ctx_o(su_c), .invalid_o(su_invalid),
        .inv_x_o(su_ix), .inv_y_o(su_iy), .inv_z_o(su_iz),
        .kx_o(su_kx), .ky_o(su_ky), .kz_o(su_kz), .sx_o(su_sx), .sy_o(su_sy),
        .busy_o(setup_busy_o));

    // ---------------------------------------------------------------- context memories
    // read addresses: bc (a node response), tc (a triangle response), trc (a triangle
    // result), pr_c_q (a pop), nq_head (a node fetch), lq_head (a leaf), fq_head (a result)
    wire [CW-1:0]    bc, tc, trc, pr_c;
    wire             tr_acc;
    wire [W-1:0]     tr_t, tr_u, tr_v;
    wire [31:0]      tr_prim;
    wire [4*W-1:0]   ray_b, ray_t;             // {tmin, oz, oy, ox}
    wire [W-1:0]     tmax_b, tmax_t, tmax_p, rt_b, rt_t, rt_p, rt_f;
    wire [3*W-1:0]   inv_b;                    // {iz, iy, ix}
    wire [2*W+31:0]  uvp_f;                    // {prim, v, u}
    wire [31:0]      id_f;
    ctx_ram #(.WIDTH(4*W), .AW(CW), .NRD(2)) u_ray (
        .clk(clk), .we_i(accept), .waddr_i(free_head),
        .wdata_i({ray_data_i[8*RAY_OFF_TMIN +: W], ray_data_i[8*RAY_OFF_OZ +: W],
                  ray_data_i[8*RAY_OFF_OY +: W], ray_data_i[8*RAY_OFF_OX +: W]}),
        .raddr_i({tc, bc}), .rdata_o({ray_t, ray_b}));
    ctx_ram #(.WIDTH(W), .AW(CW), .NRD(3)) u_tmax (
        .clk(clk), .we_i(accept), .waddr_i(free_head),
        .wdata_i(ray_data_i[8*RAY_OFF_TMAX +: W]),
        .raddr_i({pr_c, trc, bc}), .rdata_o({tmax_p, tmax_t, tmax_b}));
    ctx_ram #(.WIDTH(32), .AW(CW), .NRD(1)) u_id (
        .clk(clk), .we_i(accept), .waddr_i(free_head),
        .wdata_i(ray_data_i[8*RAY_OFF_ID +: 32]), .raddr_i(fq_head), .rdata_o(id_f));
    ctx_ram #(.WIDTH(3*W), .AW(CW), .NRD(1)) u_inv (
        .clk(clk), .we_i(su_valid), .waddr_i(su_c), .wdata_i({su_iz, su_iy, su_ix}),
        .raddr_i(bc), .rdata_o(inv_b));
    ctx_ram #(.WIDTH(W), .AW(CW), .NRD(4)) u_hit_t (
        .clk(clk), .we_i(tr_acc), .waddr_i(trc), .wdata_i(tr_t),
        .raddr_i({fq_head, pr_c, trc, bc}), .rdata_o({rt_f, rt_p, rt_t, rt_b}));
    ctx_ram #(.WIDTH(2*W+32), .AW(CW), .NRD(1)) u_hit_uvp (
        .clk(clk), .we_i(tr_acc), .waddr_i(trc), .wdata_i({tr_prim, tr_v, tr_u}),
        .raddr_i(fq_head), .rdata_o(uvp_f));
    wire [W-1:0] tbest_b = flags_q[bc][0]   ? rt_b : tmax_b;
    wire [W-1:0] tbest_t = flags_q[trc][0]  ? rt_t : tmax_t;
    wire [W-1:0] tbest_p = flags_q[pr_c][0] ? rt_p : tmax_p;

    // ---------------------------------------------------------------- node fetch, box unit
    // NODE queue -> request register (its record: the root, the inner child the box result
    // chose, or the popped entry) -> node record port
    wire [IDX_W-1:0] cn_n, popn_n;
    wire [15:0]      nodes_n, nodes_f;
    reg  [IDX_W-1:0] nq_index;
    always @* begin
        case (nsrc_q[nq_head])
            SRC_CN:  nq_index = cn_n;
            SRC_POP: nq_index = popn_n;
            default: nq_index = {IDX_W{1'b0}};
        endcase
    end
    wire [15:0] nodes_nx = nfresh_q[nq_head] ? 16'd1 : nodes_n + 16'd1;
    ctx_ram #(.WIDTH(16), .AW(CW), .NRD(2)) u_nodes (
        .clk(clk), .we_i(nq_pop), .waddr_i(nq_head), .wdata_i(nodes_nx),
        .raddr_i({fq_head, nq_head}), .rdata_o({nodes_f, nodes_n}));
    wire             nr_ready;
    assign nq_pop       = nq_valid && nr_ready;
    assign node_visit_o = nq_pop;
    pipe_reg #(.WIDTH(IDX_W + CW)) u_node_req (
        .clk(clk), .rst(rst), .in_valid_i(nq_valid), .in_ready_o(nr_ready),
        .in_data_i({nq_index, nq_head}),
        .out_valid_o(node_req_valid_o), .out_ready_i(node_req_ready_i),
        .out_data_o({node_req_index_o, node_req_tag_o}));

    // node response -> input register (bounds, metas, the ray's fields) -> rt_box_pipe
    wire             bx_in_ready, bx_valid, bx_hit0, bx_hit1, bu_valid, bu_hit0, bu_hit1;
    wire [W-1:0]     bx_tn0, bx_tn1, bu_tn0, bu_tn1;
    wire [CW+63:0]   bx_tag, bu_tag;
    assign bc = node_resp_tag_i;
    wire [12*W-1:0]  bounds;
    genvar gk;
    generate
        if (QBOX == 1) begin : g_qbox
            // word 3c + a holds child c's axis-a pair q_hi << 16 | q_lo: bounds 6c + 2a (lo)
            // and 6c + 2a + 1 (hi) through rt_q2f with the axis's header word, exactly
            for (gk = 0; gk < 12; gk = gk + 1) begin : g_q2f
                localparam integer QW = gk / 2;               // packed word 3c + a
                localparam integer QA = (gk / 2) % 3;         // axis a
                rt_q2f #(.EXP_W(EXP_W), .MAN_W(MAN_W), .Q_W(Q_BITS)) u_q2f (
                    .header_i(node_hdr_i[32*QA +: 32]),
                    .q_i(node_resp_data_i[32*QW + Q_BITS*(gk % 2) +: Q_BITS]),
                    .y_o(bounds[W*gk +: W]));
            end
        end else begin : g_fbox
            for (gk = 0; gk < 12; gk = gk + 1) begin : g_bounds
                assign bounds[W*gk +: W] = node_resp_data_i[32*gk +: W];
            end
        end
    endgenerate
    // {tbest, inv, tmin o, metas + context, bounds}
    localparam integer BI_W = 12*W + CW + 64 + 4*W + 3*W + W;
    wire             bi_valid;
    wire [BI_W-1:0]  bi;
    pipe_reg #(.WIDTH(BI_W)) u_box_in (
        .clk(clk), .rst(rst), .in_valid_i(node_resp_valid_i), .in_ready_o(node_resp_ready_o),
        .in_data_i({tbest_b, inv_b, ray_b, node_resp_data_i[32*(META_W0+1) +: 32],
                    node_resp_data_i[32*META_W0 +: 32], bc, bounds}),
        .out_valid_o(bi_valid), .out_ready_i(bx_in_ready), .out_data_o(bi));
    wire [12*W-1:0]  bi_bounds = bi[0 +: 12*W];
    wire [CW+63:0]   bi_tag    = bi[12*W +: CW+64];
    wire [4*W-1:0]   bi_ray    = bi[12*W+CW+64 +: 4*W];
    wire [3*W-1:0]   bi_inv    = bi[16*W+CW+64 +: 3*W];
    wire [W-1:0]     bi_tbest  = bi[19*W+CW+64 +: W];
    rt_box_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                  .MUL_STAGES(MUL_STAGES), .FOLD(BOX_FOLD), .TAG_W(CW + 64)) u_box (
        .clk(clk), .rst(rst),
        .in_valid_i(bi_valid), .in_ready_o(bx_in_ready),
        .ray_i({bi_tbest, bi_ray[3*W +: W], bi_inv, bi_ray[0 +: 3*W]}), .bounds_i(bi_bounds),
        .tag_i(bi_tag),
        .out_valid_o(bu_valid), .out_ready_i(1'b1),
        .res_o({bu_tn1, bu_tn0, bu_hit1, bu_hit0}), .tag_o(bu_tag));
    // its results registered before the event logic
    wire             unused_bx_ready;
    pipe_reg #(.WIDTH(2 + 2*W + CW + 64)) u_box_out (
        .clk(clk), .rst(rst), .in_valid_i(bu_valid), .in_ready_o(unused_bx_ready),
        .in_data_i({bu_hit1, bu_hit0, bu_tn1, bu_tn0, bu_tag}),
        .out_valid_o(bx_valid), .out_ready_i(1'b1),
        .out_data_o({bx_hit1, bx_hit0, bx_tn1, bx_tn0, bx_tag}));
    assign box_busy_o = bi_valid && bx_in_ready;

    // ---------------------------------------------------------------- triangle fetch + unit
    // LEAF queue -> the leaf's triangles requested back to back (first or second leaf of the
    // box result, from the leaf memory)
    wire [2*(IDX_W+CNT_W)-1:0] leaf_l;         // {second n, second index, first n, first}
    wire             l_sec = sec_q[lq_head];
    reg              ti_valid_q;                // a leaf being issued
    reg [CW-1:0]     ti_c_q;
    reg [IDX_W-1:0]  ti_idx_q;
    reg [CNT_W-1:0]  ti_left_q;
    wire             ti_last = (ti_left_q == {{(CNT_W-1){1'b0}}, 1'b1});
    wire             ti_fire = ti_valid_q && tri_req_ready_i;
    assign tri_req_valid_o = ti_valid_q;
    assign tri_req_index_o = ti_idx_q;
    generate
        if (REC_IW > 0) begin : g_tq_rec
            assign tri_req_tag_o = {ti_idx_q[REC_IW-1:0], ti_last, ti_c_q};
        end else begin : g_tq_norec
            assign tri_req_tag_o = {ti_last, ti_c_q};
        end
    endgenerate
    assign lq_pop = lq_valid && (!ti_valid_q || (ti_fire && ti_last));
    always @(posedge clk) begin
        if (rst) begin
            ti_valid_q <= 1'b0;
        end else if (lq_pop) begin
            ti_valid_q <= 1'b1;
            ti_c_q     <= lq_head;
            ti_idx_q   <= l_sec ? leaf_l[IDX_W+CNT_W +: IDX_W] : leaf_l[0 +: IDX_W];
            ti_left_q  <= l_sec ? leaf_l[2*IDX_W+CNT_W +: CNT_W] : leaf_l[IDX_W +: CNT_W];
        end else if (ti_fire) begin
            ti_valid_q <= !ti_last;
            ti_idx_q   <= ti_idx_q + {{(IDX_W-1){1'b0}}, 1'b1};
            ti_left_q  <= ti_left_q - {{(CNT_W-1){1'b0}}, 1'b1};
        end
    end

    // triangle response -> input register (record, tag, the ray's fields) -> the unit
    wire             tr_in_ready, tr_valid, tr_hit, tu_valid, tu_hit;
    wire [W-1:0]     tu_t, tu_u, tu_v;
    wire [TUW-1:0]   tr_tag, tu_tag;
    assign tc = tri_resp_tag_i[CW-1:0];
    wire [3*W+5:0]   t_side;                    // the intersector's per-ray words at tc
    // the unit's tag {record bits, prim, last, context}
    wire [TUW-1:0]   tv_tag_in;
    generate
        if (REC_IW > 0) begin : g_tv_rec
            assign tv_tag_in = {tri_resp_tag_i[CW+1 +: REC_IW],
                                tri_resp_data_i[32*(TRI_WORDS-1) +: 32], tri_resp_tag_i[CW:0]};
        end else begin : g_tv_norec
            assign tv_tag_in = {tri_resp_data_i[32*(TRI_WORDS-1) +: 32], tri_resp_tag_i[CW:0]};
        end
    endgenerate
    // {side, tmin o, tag, record}
    localparam integer TV_W = TREC_W + TUW + 4*W + 3*W + 6;
    wire             tv_valid;
    wire [TV_W-1:0]  tv;
    pipe_reg #(.WIDTH(TV_W)) u_tri_in (
        .clk(clk), .rst(rst), .in_valid_i(tri_resp_valid_i), .in_ready_o(tri_resp_ready_o),
        .in_data_i({t_side, ray_t, tv_tag_in, tri_resp_data_i}),
        .out_valid_o(tv_valid), .out_ready_i(tr_in_ready), .out_data_o(tv));
    wire [TREC_W-1:0] tv_rec  = tv[0 +: TREC_W];
    wire [TUW-1:0]    tv_tag  = tv[TREC_W +: TUW];
    wire [4*W-1:0]    tv_ray  = tv[TREC_W+TUW +: 4*W];
    wire [3*W+5:0]    tv_side = tv[TREC_W+TUW+4*W +: 3*W+6];
    // the triangle unit's ray operand: o, d (Moller-Trumbore) or the shear constants, tmin
    wire [7*W-1:0]    tv_ray7 = {tv_ray[3*W +: W], tv_side[0 +: 3*W], tv_ray[0 +: 3*W]};
    // the record's 12 float words (the low W bits of its 32-bit words)
    wire [12*W-1:0]   tv_flt;
    generate
        for (gk = 0; gk < 12; gk = gk + 1) begin : g_tv_flt
            assign tv_flt[W*gk +: W] = tv_rec[32*gk +: W];
        end
    endgenerate
    generate
        if (INTERSECTOR == IS_WT) begin : g_wt
            // watertight: the shear constants of rt_setup {k = {kz, ky, kx}, Sz = 1/d_kz,
            // Sy, Sx}; record words p0 p1 p2
            reg [W-1:0] su_sz;
            always @* begin
                case (su_kz)
                    2'd0:    su_sz = su_ix;
                    2'd1:    su_sz = su_iy;
                    default: su_sz = su_iz;
                endcase
            end
            ctx_ram #(.WIDTH(3*W+6), .AW(CW), .NRD(1)) u_shear (
                .clk(clk), .we_i(su_valid), .waddr_i(su_c),
                .wdata_i({su_kz, su_ky, su_kx, su_sz, su_sy, su_sx}),
                .raddr_i(tc), .rdata_o(t_side));
            rt_tri_wt_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                             .MUL_STAGES(MUL_STAGES), .DIV_ROWS(DIV_ROWS),
                             .FOLD(TRI_FOLD), .TAG_W(TUW)) u_tri (
                .clk(clk), .rst(rst),
                .in_valid_i(tv_valid), .in_ready_o(tr_in_ready),
                .ray_i(tv_ray7), .k_i(tv_side[3*W +: 6]), .rec_i(tv_flt), .tag_i(tv_tag),
                .out_valid_o(tu_valid), .out_ready_i(1'b1),
                .res_o({tu_v, tu_u, tu_t, tu_hit}), .tag_o(tu_tag));
        end else begin : g_mt
            // Moller-Trumbore: the direction, copied at accept (rt_setup computes only 1/d);
            // record words p0 e1 e2 n
            ctx_ram #(.WIDTH(3*W), .AW(CW), .NRD(1)) u_dir (
                .clk(clk), .we_i(accept), .waddr_i(free_head),
                .wdata_i({ray_data_i[8*RAY_OFF_DZ +: W], ray_data_i[8*RAY_OFF_DY +: W],
                          ray_data_i[8*RAY_OFF_DX +: W]}),
                .raddr_i(tc), .rdata_o(t_side[3*W-1:0]));
            assign t_side[3*W +: 6] = 6'd0;
            rt_tri_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                          .MUL_STAGES(MUL_STAGES), .DIV_ROWS(DIV_ROWS),
                          .FOLD(TRI_FOLD), .TAG_W(TUW)) u_tri (
                .clk(clk), .rst(rst),
                .in_valid_i(tv_valid), .in_ready_o(tr_in_ready),
                .ray_i(tv_ray7), .k_i(tv_side[3*W +: 6]), .rec_i(tv_flt), .tag_i(tv_tag),
                .out_valid_o(tu_valid), .out_ready_i(1'b1),
                .res_o({tu_v, tu_u, tu_t, tu_hit}), .tag_o(tu_tag));
        end
    endgenerate
    assign tri_busy_o = tv_valid && tr_in_ready;
    // its results registered before the event logic
    wire             unused_tr_ready;
    pipe_reg #(.WIDTH(1 + 3*W + TUW)) u_tri_out (
        .clk(clk), .rst(rst), .in_valid_i(tu_valid), .in_ready_o(unused_tr_ready),
        .in_data_i({tu_hit, tu_v, tu_u, tu_t, tu_tag}),
        .out_valid_o(tr_valid), .out_ready_i(1'b1),
        .out_data_o({tr_hit, tr_v, tr_u, tr_t, tr_tag}));

    // ---------------------------------------------------------------- pop read stage
    reg              pr_valid_q, pr_empty_q;
    reg [CW-1:0]     pr_c_q;
    reg [IDX_W+W-1:0] stack_rd_q;
    assign pr_c = pr_c_q;
    wire [SP_W-1:0]  pq_sp    = sp_q[pq_head];
    wire             pq_empty = (pq_sp == {SP_W{1'b0}});
    wire [SP_W-1:0]  pq_sp1   = pq_sp - {{(SP_W-1){1'b0}}, 1'b1};
    assign pq_pop = pq_valid;                   // every cycle: the event lane always takes it
    always @(posedge clk) begin
        if (rst) pr_valid_q <= 1'b0;
        else     pr_valid_q <= pq_pop;
        if (pq_pop) begin
            pr_c_q     <= pq_head;
            pr_empty_q <= pq_empty;
            stack_rd_q <= stack_mem[{pq_head, pq_sp1[SA-1:0]}];
        end
    end

    // ---------------------------------------------------------------- events
    wire g_box = bx_valid;
    wire g_tri = tr_valid;
    wire g_pop = pr_valid_q;
    wire g_set = su_valid;

    // box result: the children in order (rt_core S_BOXWAIT .. S_INNER)
    wire [CW-1:0] bxc = bx_tag[CW-1:0];
    wire [31:0]   m0  = bx_tag[CW +: 32];
    wire [31:0]   m1  = bx_tag[CW+32 +: 32];
    wire h0 = bx_hit0 && (!m0[META_LEAF_BIT] || m0[META_COUNT_LSB +: CNT_W] != {CNT_W{1'b0}});
    wire h1 = bx_hit1 && (!m1[META_LEAF_BIT] || m1[META_COUNT_LSB +: CNT_W] != {CNT_W{1'b0}});
    wire tn1_lt_tn0;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_order (
        .a_i(bx_tn1), .b_i(bx_tn0), .lt_o(tn1_lt_tn0), .eq_o(), .unord_o());
    wire [31:0]  m_near  = tn1_lt_tn0 ? m1 : m0;
    wire [31:0]  m_far   = tn1_lt_tn0 ? m0 : m1;
    wire         h_near  = tn1_lt_tn0 ? h1 : h0;
    wire         h_far   = tn1_lt_tn0 ? h0 : h1;
    wire [W-1:0] tn_far  = tn1_lt_tn0 ? bx_tn0 : bx_tn1;
    wire lf_near = h_near && m_near[META_LEAF_BIT];
    wire lf_far  = h_far && m_far[META_LEAF_BIT];
    wire in_near = h_near && !m_near[META_LEAF_BIT];
    wire in_far  = h_far && !m_far[META_LEAF_BIT];
    wire [SP_W-1:0] bx_sp   = sp_q[bxc];
    wire            bx_full = (bx_sp == STACK_DEPTH[SP_W-1:0]);
    wire            bx_push = g_box && in_near && in_far && !bx_full;
    // the box result's leaves (the nearer hit leaf first, the farther second) and inner
    // child (the nearer hit one), read when the LEAF queue / a descent takes the context
    wire [31:0]  m_lf1 = lf_near ? m_near : m_far;
    wire [31:0]  m_in  = in_near ? m_near : m_far;
    ctx_ram #(.WIDTH(2*(IDX_W+CNT_W)), .AW(CW), .NRD(1)) u_leaf (
        .clk(clk), .we_i(g_box), .waddr_i(bxc),
        .wdata_i({m_far[META_COUNT_LSB +: CNT_W], m_far[IDX_W-1:0],
                  m_lf1[META_COUNT_LSB +: CNT_W], m_lf1[IDX_W-1:0]}),
        .raddr_i(lq_head), .rdata_o(leaf_l));
    ctx_ram #(.WIDTH(IDX_W), .AW(CW), .NRD(1)) u_child (
        .clk(clk), .we_i(g_box), .waddr_i(bxc), .wdata_i(m_in[IDX_W-1:0]),
        .raddr_i(nq_head), .rdata_o(cn_n));

    // triangle result: retire in record order
    assign trc     = tr_tag[CW-1:0];
    wire   tr_last = tr_tag[CW];
    assign tr_prim = tr_tag[CW+1 +: 32];
    wire          t_lt_best;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_best (
        .a_i(tr_t), .b_i(tbest_t), .lt_o(t_lt_best), .eq_o(), .unord_o());
    wire tr_live = !done_q[trc];
    assign tr_acc  = g_tri && tr_live && tr_hit && t_lt_best;
    wire tr_end  = tr_acc && any_q[trc];                 // any-hit: the ray ends here
    assign tri_test_o = g_tri && tr_live;
    // the triangle count, read-modify-written (saturating at 16'hFFFF as rt_core)
    wire [15:0] tris_t, tris_f;
    wire [15:0] tris_old = tfresh_q[trc] ? 16'd0 : tris_t;
    wire        tris_inc = g_tri && tr_live && tris_old != 16'hFFFF;
    ctx_ram #(.WIDTH(16), .AW(CW), .NRD(2)) u_tris (
        .clk(clk), .we_i(tris_inc), .waddr_i(trc), .wdata_i(tris_old + 16'd1),
        .raddr_i({fq_head, trc}), .rdata_o({tris_f, tris_t}));

    // pop result
    wire [W-1:0]     pop_tn   = stack_rd_q[W-1:0];
    wire [IDX_W-1:0] pop_node = stack_rd_q[W +: IDX_W];
    wire             best_lt_tn;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_pop (
        .a_i(tbest_p), .b_i(pop_tn), .lt_o(best_lt_tn), .eq_o(), .unord_o());
    ctx_ram #(.WIDTH(IDX_W), .AW(CW), .NRD(1)) u_popn (
        .clk(clk), .we_i(g_pop), .waddr_i(pr_c_q), .wdata_i(pop_node),
        .raddr_i(nq_head), .rdata_o(popn_n));

    // the events of this cycle: which context goes where (a descent's record is the box
    // result's inner child on lanes 0 and 1, the popped entry on lane 2)
    always @* begin
        ev_c[0] = bxc;    ev_dest[0] = D_NONE; ev_desc[0] = 1'b0;
        ev_c[1] = trc;    ev_dest[1] = D_NONE; ev_desc[1] = 1'b0;
        ev_c[2] = pr_c_q; ev_dest[2] = D_NONE; ev_desc[2] = 1'b0;
        ev_c[3] = su_c;   ev_dest[3] = D_NONE; ev_desc[3] = 1'b0;
        if (g_box) begin
            if (lf_near || lf_far)      ev_dest[0] = D_LEAF;
            else if (in_near || in_far) ev_desc[0] = 1'b1;
            else                        ev_dest[0] = D_POP;
        end
        if (g_tri && tr_last) begin
            if (!tr_live || tr_end) ev_dest[1] = D_FIN;
            else if (l2_q[trc])     ev_dest[1] = D_LEAF;
            else if (cd_q[trc])     ev_desc[1] = 1'b1;
            else                    ev_dest[1] = D_POP;
        end
        if (g_pop) begin
            if (pr_empty_q)      ev_dest[2] = D_FIN;
            else if (best_lt_tn) ev_dest[2] = D_POP;      // beyond the closest hit: the next
            else                 ev_desc[2] = 1'b1;
        end
        if (g_set) ev_dest[3] = su_invalid ? D_FIN : D_NODE;
    end

    // ---------------------------------------------------------------- context flags
    integer li;
    always @(posedge clk) begin
        // a new ray
        if (accept) begin
            any_q[free_head]    <= |(ray_data_i[8*RAY_OFF_FLAGS +: 8] & RAY_FLAG_ANY_HIT);
            flags_q[free_head]  <= 4'd0;
            nfresh_q[free_head] <= 1'b1;
            tfresh_q[free_head] <= 1'b1;
            bud_q[free_head]    <= 1'b0;
            done_q[free_head]   <= 1'b0;
            l2_q[free_head]     <= 1'b0;
            sp_q[free_head]     <= {SP_W{1'b0}};
        end
        // its setup
        if (g_set) begin
            nsrc_q[su_c] <= SRC_ROOT;
            if (su_invalid) flags_q[su_c][2] <= 1'b1;
        end
        // a node fetch
        if (nq_pop) begin
            nfresh_q[nq_head] <= 1'b0;
            bud_q[nq_head]    <= (nodes_nx == BUDGET_16);
        end
        // a box result
        if (g_box) begin
            l2_q[bxc]  <= lf_near && lf_far;
            sec_q[bxc] <= 1'b0;
            cd_q[bxc]  <= in_near || in_far;
            if (in_near && in_far) begin
                if (bx_full) flags_q[bxc][1] <= 1'b1;
                else         sp_q[bxc] <= bx_sp + {{(SP_W-1){1'b0}}, 1'b1};
            end
        end
        // a triangle result
        if (tris_inc) tfresh_q[trc] <= 1'b0;
        if (tr_acc)   flags_q[trc][0] <= 1'b1;
        if (tr_end)   done_q[trc] <= 1'b1;
        if (g_tri && tr_last && tr_live && !tr_end && l2_q[trc]) begin
            l2_q[trc]  <= 1'b0;
            sec_q[trc] <= 1'b1;
        end
        // a pop: the entry is taken off the stack when it is read
        if (pq_pop && !pq_empty) sp_q[pq_head] <= pq_sp1;
        // descents
        if (ev_desc[0] && !ev_budget[0]) nsrc_q[bxc]    <= SRC_CN;
        if (ev_desc[1] && !ev_budget[1]) nsrc_q[trc]    <= SRC_CN;
        if (ev_desc[2] && !ev_budget[2]) nsrc_q[pr_c_q] <= SRC_POP;
        for (li = 0; li < NL; li = li + 1) begin
            if (ev_budget[li]) flags_q[ev_c[li]][3] <= 1'b1;
        end
    end
    always @(posedge clk) begin
        if (bx_push) stack_mem[{bxc, bx_sp[SA-1:0]}] <= {m_far[IDX_W-1:0], tn_far};
    end

    // ---------------------------------------------------------------- results
    // a ray without a hit reports t = +inf, u = v = 0, prim = 0xFFFFFFFF; counts 0 until
    // the first node fetch / counted triangle
    wire        hit_f = flags_q[fq_head][0];
    assign hit_valid_o = fq_valid;
    assign fq_pop      = fq_valid && hit_ready_i;
    wire [W-1:0] res_t = hit_f ? rt_f : POS_INF;
    wire [W-1:0] res_u = hit_f ? uvp_f[0 +: W] : {W{1'b0}};
    wire [W-1:0] res_v = hit_f ? uvp_f[W +: W] : {W{1'b0}};
    wire [31:0]  res_p = hit_f ? uvp_f[2*W +: 32] : 32'hFFFF_FFFF;
    wire [15:0]  res_n = nfresh_q[fq_head] ? 16'd0 : nodes_f;
    wire [15:0]  res_m = tfresh_q[fq_head] ? 16'd0 : tris_f;
    // the closest hit's record index (REC_IW > 0), written with the hit
    generate
        if (REC_IW > 0) begin : g_hit_rec
            wire [REC_IW-1:0] rec_f;
            ctx_ram #(.WIDTH(REC_IW), .AW(CW), .NRD(1)) u_hit_rec (
                .clk(clk), .we_i(tr_acc), .waddr_i(trc), .wdata_i(tr_tag[CW+33 +: REC_IW]),
                .raddr_i(fq_head), .rdata_o(rec_f));
            if (REC_IW < IDX_W) begin : g_pad
                assign hit_rec_o = hit_f ? {{(IDX_W-REC_IW){1'b0}}, rec_f} : {IDX_W{1'b0}};
            end else begin : g_full
                assign hit_rec_o = hit_f ? rec_f : {IDX_W{1'b0}};
            end
        end else begin : g_no_hit_rec
            assign hit_rec_o = {IDX_W{1'b0}};
        end
    endgenerate
    rt_hit_pack #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_hit_pack (
        .id_i(id_f), .flags_i(flags_q[fq_head]), .tuv_i({res_v, res_u, res_t}), .prim_i(res_p),
        .nodes_i(res_n), .tris_i(res_m), .hit_o(hit_data_o)
    );
    assign busy_o = (free_count != N_CTX[CW:0]) || ray_valid_i;

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, ray_data_i, node_resp_data_i, tri_resp_data_i, tv_rec, pq_sp1,
                       tr_tag, bx_tag, node_hdr_i, su_sx, su_sy, su_kx, su_ky, su_kz, t_side,
                       tv_side, m_lf1, m_in,
                       unused_bx_ready, unused_tr_ready};
    // verilator lint_on UNUSEDSIGNAL
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
