`default_nettype none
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
module rt_core_mt #(
    parameter integer EXP_W       = 8,     // float exponent bits
    parameter integer MAN_W       = 23,    // float fraction bits
    parameter integer N_CTX       = 32,    // rays in flight (power of two, 4..256)
    parameter integer STACK_DEPTH = 32,    // traversal stack entries per context (power of two)
    parameter integer ADD_STAGES  = 2,     // fp_add pipeline stages
    parameter integer MUL_STAGES  = 2,     // fp_mul pipeline stages
    parameter integer DIV_ROWS    = 1,     // fp_div_pipe quotient bits per stage
    parameter integer INTERSECTOR = 1,     // ISECT_WATERTIGHT or ISECT_MT (see below)
    parameter integer QBOX        = 0,     // 1: quantized node records (q16; fp32 only)
    parameter integer STEP_BUDGET = 65535, // node records one ray may visit (1..65535)
    parameter integer RAY_W       = 296,   // RAY_BYTES * 8
    parameter integer HIT_W       = 200,   // HIT_BYTES * 8
    parameter integer NREC_W      = 448,   // NODE_WORDS * 32 (QBOX: QNODE_WORDS * 32)
    parameter integer TREC_W      = 416,   // TRI_WORDS * 32
    parameter integer IDX_W       = 24     // record index bits (META_INDEX_BITS)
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
    output wire [CW:0]          tri_req_tag_o,
    input  wire                 tri_resp_valid_i,
    output wire                 tri_resp_ready_o,
    input  wire [TREC_W-1:0]    tri_resp_data_i,
    input  wire [CW:0]          tri_resp_tag_i,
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

    generate
        if (EXP_W < 3 || EXP_W > 8 || MAN_W < 2 || MAN_W > 23) begin : g_bad_fmt
            rtunit_param_error_rt_core_mt_float_format u_err();
        end
        if (N_CTX < 4 || N_CTX > 256 || (1 << CW) != N_CTX) begin : g_bad_ctx
            rtunit_param_error_rt_core_mt_n_ctx_power_of_two_4_to_256 u_err();
        end
        if (STACK_DEPTH < 2 || (1 << SA) != STACK_DEPTH) begin : g_bad_stack
            rtunit_param_error_rt_core_mt_stack_depth_power_of_two u_err();
        end
        if (ADD_STAGES < 1 || MUL_STAGES < 1 || DIV_ROWS < 1) begin : g_bad_stages
            rtunit_param_error_rt_core_mt_stages u_err();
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
        if (RAY_W != RAY_BYTES * 8 || HIT_W != HIT_BYTES * 8 || NREC_W != NREC_WORDS * 32
            || TREC_W != TRI_WORDS * 32 || IDX_W != META_INDEX_BITS) begin : g_bad_w
            rtunit_param_error_rt_core_mt_widths_differ_from_protocol u_err();
        end
    endgenerate

    // ---------------------------------------------------------------- contexts
    // ray (at accept): o, tmin, id, any-hit; setup (rt_setup): inv; the intersector's own
    // per-ray words (d, or kx ky kz Sx Sy) sit in its generate branch below
    reg [W-1:0]  ox_q [0:N_CTX-1], oy_q [0:N_CTX-1], oz_q [0:N_CTX-1], tmin_q [0:N_CTX-1];
    reg [31:0]   id_q [0:N_CTX-1];
    reg          any_q [0:N_CTX-1];
    reg [W-1:0]  ix_q [0:N_CTX-1], iy_q [0:N_CTX-1], iz_q [0:N_CTX-1];
    // traversal and result
    reg [W-1:0]  tbest_q [0:N_CTX-1];
    reg [W-1:0]  rt_q [0:N_CTX-1], ru_q [0:N_CTX-1], rv_q [0:N_CTX-1];
    reg [31:0]   rprim_q [0:N_CTX-1];
    reg [3:0]    flags_q [0:N_CTX-1];           // {budget, invalid, overflow, hit}
    reg [15:0]   nodes_q [0:N_CTX-1], tris_q [0:N_CTX-1];
    reg          done_q [0:N_CTX-1];            // any-hit ended it during a leaf
    reg [IDX_W-1:0] node_q [0:N_CTX-1];         // record the NODE queue fetches
    reg [IDX_W-1:0] lf_q [0:N_CTX-1];           // leaf the LEAF queue tests
    reg [CNT_W-1:0] lfn_q [0:N_CTX-1];
    reg          l2_q [0:N_CTX-1];              // a second leaf waits
    reg [IDX_W-1:0] l2f_q [0:N_CTX-1];
    reg [CNT_W-1:0] l2n_q [0:N_CTX-1];
    reg          cd_q [0:N_CTX-1];              // after the leaves: descend (1) or pop (0)
    reg [IDX_W-1:0] cn_q [0:N_CTX-1];           // ... into this record
    reg [SP_W-1:0] sp_q [0:N_CTX-1];
    // stacks: one block RAM, entry {node, tn} at {ctx, sp}
    reg [IDX_W+W-1:0] stack_mem [0:N_CTX*STACK_DEPTH-1];

    // ---------------------------------------------------------------- queues
    wire          free_valid, nq_valid, lq_valid, pq_valid, fq_valid;
    wire [CW-1:0] free_head, nq_head, lq_head, pq_head, fq_head;
    wire          free_pop, nq_pop, lq_pop, pq_pop, fq_pop;
    wire [CW:0]   free_count;
    // Four event lanes run in parallel every cycle (0 box result, 1 triangle result, 2 pop,
    // 3 finished setup), each on its own context; lane j moves context ev_c[j] to ev_dest[j].
    localparam integer NL = 4;
    localparam [2:0] D_NONE = 3'd0, D_NODE = 3'd1, D_LEAF = 3'd2, D_POP = 3'd3, D_FIN = 3'd4;
    reg  [CW-1:0]    ev_c    [0:NL-1];
    reg  [2:0]       ev_dest [0:NL-1];
    reg              ev_desc [0:NL-1];           // a descent into ev_to (budget checked)
    reg  [IDX_W-1:0] ev_to   [0:NL-1];
    wire [NL-1:0]    ev_budget;                  // ... that would exceed STEP_BUDGET
    wire [NL-1:0]    to_node, to_leaf, to_pop, to_fin;
    wire [NL*CW-1:0] ev_cs;
    genvar gl;
    generate
        for (gl = 0; gl < NL; gl = gl + 1) begin : g_lane
            assign ev_budget[gl] = ev_desc[gl] && (nodes_q[ev_c[gl]] == BUDGET_16);
            assign to_node[gl] = (ev_desc[gl] && !ev_budget[gl]) || ev_dest[gl] == D_NODE;
            assign to_leaf[gl] = (ev_dest[gl] == D_LEAF);
            assign to_pop[gl]  = (ev_dest[gl] == D_POP);
            assign to_fin[gl]  = ev_budget[gl] || ev_dest[gl] == D_FIN;
            assign ev_cs[CW*gl +: CW] = ev_c[gl];
        end
    endgenerate

    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .INIT_FULL(1)) u_free (
        .clk(clk), .rst(rst), .in_valid_i(fq_pop), .in_ready_o(), .in_data_i(fq_head),
        .out_valid_o(free_valid), .out_ready_i(free_pop), .out_data_o(free_head),
        .count_o(free_count));
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_nodeq (
        .clk(clk), .rst(rst), .in_valid_i(to_node), .in_ready_o(), .in_data_i(ev_cs),
        .out_valid_o(nq_valid), .out_ready_i(nq_pop), .out_data_o(nq_head), .count_o());
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_leafq (
        .clk(clk), .rst(rst), .in_valid_i(to_leaf), .in_ready_o(), .in_data_i(ev_cs),
        .out_valid_o(lq_valid), .out_ready_i(lq_pop), .out_data_o(lq_head), .count_o());
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_popq (
        .clk(clk), .rst(rst), .in_valid_i(to_pop), .in_ready_o(), .in_data_i(ev_cs),
        .out_valid_o(pq_valid), .out_ready_i(pq_pop), .out_data_o(pq_head), .count_o());
    rt_queue #(.WIDTH(CW), .DEPTH(N_CTX), .NIN(NL)) u_finq (
        .clk(clk), .rst(rst), .in_valid_i(to_fin), .in_ready_o(), .in_data_i(ev_cs),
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

    // ---------------------------------------------------------------- node fetch, box unit
    wire             bx_in_ready, bx_valid, bx_hit0, bx_hit1;
    wire [W-1:0]     bx_tn0, bx_tn1;
    wire [CW+63:0]   bx_tag;
    assign node_req_valid_o = nq_valid;
    assign node_req_index_o = node_q[nq_head];
    assign node_req_tag_o   = nq_head;
    assign nq_pop           = nq_valid && node_req_ready_i;
    assign node_visit_o     = nq_pop;
    wire [CW-1:0]    bc = node_resp_tag_i;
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
    rt_box_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                  .MUL_STAGES(MUL_STAGES), .TAG_W(CW + 64)) u_box (
        .clk(clk), .rst(rst),
        .in_valid_i(node_resp_valid_i), .in_ready_o(bx_in_ready),
        .o_x_i(ox_q[bc]), .o_y_i(oy_q[bc]), .o_z_i(oz_q[bc]),
        .inv_x_i(ix_q[bc]), .inv_y_i(iy_q[bc]), .inv_z_i(iz_q[bc]),
        .tmin_i(tmin_q[bc]), .tbest_i(tbest_q[bc]), .bounds_i(bounds),
        .tag_i({node_resp_data_i[32*(META_W0+1) +: 32], node_resp_data_i[32*META_W0 +: 32], bc}),
        .out_valid_o(bx_valid), .out_ready_i(1'b1),
        .hit0_o(bx_hit0), .hit1_o(bx_hit1), .tn0_o(bx_tn0), .tn1_o(bx_tn1), .tag_o(bx_tag));
    assign node_resp_ready_o = bx_in_ready;
    assign box_busy_o        = node_resp_valid_i && bx_in_ready;

    // ---------------------------------------------------------------- triangle fetch + unit
    reg              ti_valid_q;                // a leaf being issued
    reg [CW-1:0]     ti_c_q;
    reg [IDX_W-1:0]  ti_idx_q;
    reg [CNT_W-1:0]  ti_left_q;
    wire             ti_last = (ti_left_q == {{(CNT_W-1){1'b0}}, 1'b1});
    wire             ti_fire = ti_valid_q && tri_req_ready_i;
    assign tri_req_valid_o = ti_valid_q;
    assign tri_req_index_o = ti_idx_q;
    assign tri_req_tag_o   = {ti_last, ti_c_q};
    assign lq_pop = lq_valid && (!ti_valid_q || (ti_fire && ti_last));
    always @(posedge clk) begin
        if (rst) begin
            ti_valid_q <= 1'b0;
        end else if (lq_pop) begin
            ti_valid_q <= 1'b1;
            ti_c_q     <= lq_head;
            ti_idx_q   <= lf_q[lq_head];
            ti_left_q  <= lfn_q[lq_head];
        end else if (ti_fire) begin
            ti_valid_q <= !ti_last;
            ti_idx_q   <= ti_idx_q + {{(IDX_W-1){1'b0}}, 1'b1};
            ti_left_q  <= ti_left_q - {{(CNT_W-1){1'b0}}, 1'b1};
        end
    end

    wire             tr_in_ready, tr_valid, tr_hit;
    wire [W-1:0]     tr_t, tr_u, tr_v;
    wire [CW+32:0]   tr_tag;
    wire [CW-1:0]    tc = tri_resp_tag_i[CW-1:0];
    wire [CW+32:0]   tr_in_tag = {tri_resp_data_i[32*(TRI_WORDS-1) +: 32], tri_resp_tag_i};
    generate
        if (INTERSECTOR == IS_WT) begin : g_wt
            // watertight: the shear constants from rt_setup; record words p0 p1 p2
            reg [W-1:0]  sx_q [0:N_CTX-1], sy_q [0:N_CTX-1];
            reg [5:0]    k_q [0:N_CTX-1];               // {kz, ky, kx}
            always @(posedge clk) begin
                if (su_valid) begin
                    sx_q[su_c] <= su_sx;
                    sy_q[su_c] <= su_sy;
                    k_q[su_c]  <= {su_kz, su_ky, su_kx};
                end
            end
            wire [9*W-1:0] verts;
            for (gk = 0; gk < 9; gk = gk + 1) begin : g_verts
                assign verts[W*gk +: W] = tri_resp_data_i[32*gk +: W];
            end
            wire [5:0]   tk  = k_q[tc];
            reg  [W-1:0] t_sz;
            always @* begin
                case (tk[5:4])
                    2'd0:    t_sz = ix_q[tc];
                    2'd1:    t_sz = iy_q[tc];
                    default: t_sz = iz_q[tc];
                endcase
            end
            rt_tri_wt_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                             .MUL_STAGES(MUL_STAGES), .DIV_ROWS(DIV_ROWS),
                             .TAG_W(CW + 33)) u_tri (
                .clk(clk), .rst(rst),
                .in_valid_i(tri_resp_valid_i), .in_ready_o(tr_in_ready),
                .o_x_i(ox_q[tc]), .o_y_i(oy_q[tc]), .o_z_i(oz_q[tc]),
                .kx_i(tk[1:0]), .ky_i(tk[3:2]), .kz_i(tk[5:4]),
                .sx_i(sx_q[tc]), .sy_i(sy_q[tc]), .sz_i(t_sz), .tmin_i(tmin_q[tc]),
                .verts_i(verts), .tag_i(tr_in_tag),
                .out_valid_o(tr_valid), .out_ready_i(1'b1),
                .hit_o(tr_hit), .t_o(tr_t), .u_o(tr_u), .v_o(tr_v), .tag_o(tr_tag));
        end else begin : g_mt
            // Moller-Trumbore: the direction, copied at accept (rt_setup computes only 1/d);
            // record words p0 e1 e2 n
            reg [W-1:0]  dx_q [0:N_CTX-1], dy_q [0:N_CTX-1], dz_q [0:N_CTX-1];
            always @(posedge clk) begin
                if (accept) begin
                    dx_q[free_head] <= ray_data_i[8*RAY_OFF_DX +: W];
                    dy_q[free_head] <= ray_data_i[8*RAY_OFF_DY +: W];
                    dz_q[free_head] <= ray_data_i[8*RAY_OFF_DZ +: W];
                end
            end
            wire [12*W-1:0] rec;
            for (gk = 0; gk < 12; gk = gk + 1) begin : g_rec
                assign rec[W*gk +: W] = tri_resp_data_i[32*gk +: W];
            end
            rt_tri_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                          .MUL_STAGES(MUL_STAGES), .DIV_ROWS(DIV_ROWS),
                          .TAG_W(CW + 33)) u_tri (
                .clk(clk), .rst(rst),
                .in_valid_i(tri_resp_valid_i), .in_ready_o(tr_in_ready),
                .o_x_i(ox_q[tc]), .o_y_i(oy_q[tc]), .o_z_i(oz_q[tc]),
                .d_x_i(dx_q[tc]), .d_y_i(dy_q[tc]), .d_z_i(dz_q[tc]), .tmin_i(tmin_q[tc]),
                .rec_i(rec), .tag_i(tr_in_tag),
                .out_valid_o(tr_valid), .out_ready_i(1'b1),
                .hit_o(tr_hit), .t_o(tr_t), .u_o(tr_u), .v_o(tr_v), .tag_o(tr_tag));
        end
    endgenerate
    assign tri_resp_ready_o = tr_in_ready;
    assign tri_busy_o       = tri_resp_valid_i && tr_in_ready;

    // ---------------------------------------------------------------- pop read stage
    reg              pr_valid_q, pr_empty_q;
    reg [CW-1:0]     pr_c_q;
    reg [IDX_W+W-1:0] stack_rd_q;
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

    // triangle result: retire in record order
    wire [CW-1:0] trc     = tr_tag[CW-1:0];
    wire          tr_last = tr_tag[CW];
    wire [31:0]   tr_prim = tr_tag[CW+1 +: 32];
    wire          t_lt_best;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_best (
        .a_i(tr_t), .b_i(tbest_q[trc]), .lt_o(t_lt_best), .eq_o(), .unord_o());
    wire tr_live = !done_q[trc];
    wire tr_acc  = tr_live && tr_hit && t_lt_best;
    wire tr_end  = tr_acc && any_q[trc];                 // any-hit: the ray ends here
    assign tri_test_o = g_tri && tr_live;

    // pop result
    wire [W-1:0]     pop_tn   = stack_rd_q[W-1:0];
    wire [IDX_W-1:0] pop_node = stack_rd_q[W +: IDX_W];
    wire             best_lt_tn;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_pop (
        .a_i(tbest_q[pr_c_q]), .b_i(pop_tn), .lt_o(best_lt_tn), .eq_o(), .unord_o());

    // the events of this cycle: which context goes where, and a descent's record
    always @* begin
        ev_c[0] = bxc;   ev_dest[0] = D_NONE; ev_desc[0] = 1'b0; ev_to[0] = {IDX_W{1'b0}};
        ev_c[1] = trc;   ev_dest[1] = D_NONE; ev_desc[1] = 1'b0; ev_to[1] = {IDX_W{1'b0}};
        ev_c[2] = pr_c_q; ev_dest[2] = D_NONE; ev_desc[2] = 1'b0; ev_to[2] = {IDX_W{1'b0}};
        ev_c[3] = su_c;  ev_dest[3] = D_NONE; ev_desc[3] = 1'b0; ev_to[3] = {IDX_W{1'b0}};
        if (g_box) begin
            if (lf_near || lf_far) begin
                ev_dest[0] = D_LEAF;
            end else if (in_near || in_far) begin
                ev_desc[0] = 1'b1;
                ev_to[0]   = in_near ? m_near[IDX_W-1:0] : m_far[IDX_W-1:0];
            end else begin
                ev_dest[0] = D_POP;
            end
        end
        if (g_tri && tr_last) begin
            if (!tr_live || tr_end) ev_dest[1] = D_FIN;
            else if (l2_q[trc])     ev_dest[1] = D_LEAF;
            else if (cd_q[trc]) begin
                ev_desc[1] = 1'b1;
                ev_to[1]   = cn_q[trc];
            end else                ev_dest[1] = D_POP;
        end
        if (g_pop) begin
            if (pr_empty_q)      ev_dest[2] = D_FIN;
            else if (best_lt_tn) ev_dest[2] = D_POP;      // beyond the closest hit: the next
            else begin
                ev_desc[2] = 1'b1;
                ev_to[2]   = pop_node;
            end
        end
        if (g_set) ev_dest[3] = su_invalid ? D_FIN : D_NODE;
    end

    // ---------------------------------------------------------------- context updates
    integer li;
    always @(posedge clk) begin
        // a new ray
        if (accept) begin
            ox_q[free_head]    <= ray_data_i[8*RAY_OFF_OX +: W];
            oy_q[free_head]    <= ray_data_i[8*RAY_OFF_OY +: W];
            oz_q[free_head]    <= ray_data_i[8*RAY_OFF_OZ +: W];
            tmin_q[free_head]  <= ray_data_i[8*RAY_OFF_TMIN +: W];
            tbest_q[free_head] <= ray_data_i[8*RAY_OFF_TMAX +: W];
            id_q[free_head]    <= ray_data_i[8*RAY_OFF_ID +: 32];
            any_q[free_head]   <= |(ray_data_i[8*RAY_OFF_FLAGS +: 8] & RAY_FLAG_ANY_HIT);
            rt_q[free_head]    <= POS_INF;
            ru_q[free_head]    <= {W{1'b0}};
            rv_q[free_head]    <= {W{1'b0}};
            rprim_q[free_head] <= 32'hFFFF_FFFF;
            flags_q[free_head] <= 4'd0;
            nodes_q[free_head] <= 16'd0;
            tris_q[free_head]  <= 16'd0;
            done_q[free_head]  <= 1'b0;
            l2_q[free_head]    <= 1'b0;
            sp_q[free_head]    <= {SP_W{1'b0}};
        end
        // its setup
        if (g_set) begin
            ix_q[su_c] <= su_ix;
            iy_q[su_c] <= su_iy;
            iz_q[su_c] <= su_iz;
            node_q[su_c] <= {IDX_W{1'b0}};
            if (su_invalid) flags_q[su_c][2] <= 1'b1;
            else            nodes_q[su_c] <= 16'd1;
        end
        // a box result
        if (g_box) begin
            lf_q[bxc]  <= lf_near ? m_near[IDX_W-1:0] : m_far[IDX_W-1:0];
            lfn_q[bxc] <= lf_near ? m_near[META_COUNT_LSB +: CNT_W]
                                  : m_far[META_COUNT_LSB +: CNT_W];
            l2_q[bxc]  <= lf_near && lf_far;
            l2f_q[bxc] <= m_far[IDX_W-1:0];
            l2n_q[bxc] <= m_far[META_COUNT_LSB +: CNT_W];
            cd_q[bxc]  <= in_near || in_far;
            cn_q[bxc]  <= in_near ? m_near[IDX_W-1:0] : m_far[IDX_W-1:0];
            if (in_near && in_far) begin
                if (bx_full) flags_q[bxc][1] <= 1'b1;
                else         sp_q[bxc] <= bx_sp + {{(SP_W-1){1'b0}}, 1'b1};
            end
        end
        // a triangle result
        if (g_tri) begin
            if (tr_live && tris_q[trc] != 16'hFFFF) tris_q[trc] <= tris_q[trc] + 16'd1;
            if (tr_acc) begin
                tbest_q[trc]    <= tr_t;
                rt_q[trc]       <= tr_t;
                ru_q[trc]       <= tr_u;
                rv_q[trc]       <= tr_v;
                rprim_q[trc]    <= tr_prim;
                flags_q[trc][0] <= 1'b1;
            end
            if (tr_end) done_q[trc] <= 1'b1;
            if (tr_last && tr_live && !tr_end && l2_q[trc]) begin
                l2_q[trc]  <= 1'b0;
                lf_q[trc]  <= l2f_q[trc];
                lfn_q[trc] <= l2n_q[trc];
            end
        end
        // a pop: the entry is taken off the stack when it is read
        if (pq_pop && !pq_empty) sp_q[pq_head] <= pq_sp1;
        // descents
        for (li = 0; li < NL; li = li + 1) begin
            if (ev_desc[li]) begin
                if (ev_budget[li]) begin
                    flags_q[ev_c[li]][3] <= 1'b1;
                end else begin
                    node_q[ev_c[li]]  <= ev_to[li];
                    nodes_q[ev_c[li]] <= nodes_q[ev_c[li]] + 16'd1;
                end
            end
        end
    end
    always @(posedge clk) begin
        if (bx_push) stack_mem[{bxc, bx_sp[SA-1:0]}] <= {m_far[IDX_W-1:0], tn_far};
    end

    // ---------------------------------------------------------------- results
    assign hit_valid_o = fq_valid;
    assign fq_pop      = fq_valid && hit_ready_i;
    wire [31:0] t32, u32, v32;
    generate
        if (W < 32) begin : g_pad
            assign t32 = {{(32-W){1'b0}}, rt_q[fq_head]};
            assign u32 = {{(32-W){1'b0}}, ru_q[fq_head]};
            assign v32 = {{(32-W){1'b0}}, rv_q[fq_head]};
        end else begin : g_nopad
            assign t32 = rt_q[fq_head];
            assign u32 = ru_q[fq_head];
            assign v32 = rv_q[fq_head];
        end
    endgenerate
    wire [3:0]  fl  = flags_q[fq_head];
    wire [7:0]  res_flags = (fl[0] ? HIT_FLAG_HIT : 8'd0) | (fl[1] ? HIT_FLAG_OVERFLOW : 8'd0)
                          | (fl[2] ? HIT_FLAG_INVALID : 8'd0) | (fl[3] ? HIT_FLAG_BUDGET : 8'd0);
    assign hit_data_o = {tris_q[fq_head], nodes_q[fq_head], rprim_q[fq_head], v32, u32, t32,
                         res_flags, id_q[fq_head]};
    assign busy_o = (free_count != N_CTX[CW:0]) || ray_valid_i;

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, ray_data_i, node_resp_data_i, tri_resp_data_i, pq_sp1, tr_tag,
                       bx_tag, node_hdr_i, su_sx, su_sy, su_kx, su_ky, su_kz};
    // verilator lint_on UNUSEDSIGNAL
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
