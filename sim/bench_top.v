`default_nettype none
// bench_top: throughput testbench of one traversal core, saturated (rtunit.measure.bench).
//
// The scene is preloaded into the core's two scene memories (read with $readmemh, written
// through the memories' upload ports one word per cycle while the core is held in reset; the
// cycle count starts after that), the rays are preloaded too and offered at full rate
// (ray_valid_i is high from the first cycle until the last ray is
// taken, the next record on the stream the cycle after), and the hit sink is always ready.
// No UART, no frame protocol: the core alone, as fast as it can go.
//
// Plusargs: +nodes=FILE +tris=FILE (32-bit words, one per line), +rays=FILE (one
// RAY_BYTES*8-bit record per line, the rt_core ray stream layout), +n=N, +out=FILE;
// optionally +bp=P (the hit sink refuses P % of cycles) and +mstall=P (both memories refuse
// P % of requests), random with +seed=S (tests; the figures are taken without). The
// results go to +out, one HIT_BYTES*8-bit record per line in the order they leave the core,
// then one line "stats" followed by "name value" pairs:
//   cycles  - from the first cycle a ray is offered to the cycle the last result is taken
//   busy    - cycles the core has a ray in flight (busy_o)
//   visits, tests - node records fetched, triangle tests started (the core's pulses)
//   setup, box, tri - cycles the core spends in its ray setup, in node fetch + box test, in
//             triangle fetch + test (the per-core probes below; for rt_core_mt: cycles its
//             divider, box unit, triangle unit take an operation)
//
// CORE selects the core: 0 = rt_core (one ray at a time) on scene_ram, 1 = rt_core_mt (many
// rays in flight, N_CTX contexts) on rt_rec_bram. Parameters are the cores' parameters.
`timescale 1ns/1ps
module bench_top #(
    parameter integer CORE           = 0,        // 0: rt_core (sequential), 1: rt_core_mt
    parameter integer EXP_W          = 8,
    parameter integer MAN_W          = 23,
    parameter integer NODE_WORDS_CAP = 1 << 17,  // node memory words (power of two)
    parameter integer TRI_WORDS_CAP  = 1 << 17,  // triangle memory words (power of two)
    parameter integer MAX_RAYS       = 1 << 17,  // ray memory records
    parameter integer STACK_DEPTH    = 32,
    parameter integer ADD_STAGES     = 2,
    parameter integer MUL_STAGES     = 2,
    parameter integer INTERSECTOR    = 0,
    parameter integer TRI_RF         = 0,
    parameter integer QBOX           = 0,
    parameter integer N_CTX          = 32,       // rt_core_mt contexts
    parameter integer BOX_FOLD       = 1,        // rt_core_mt BOX_FOLD / TRI_FOLD
    parameter integer TRI_FOLD       = 1,
    parameter integer DIV_ROWS       = 1,        // rt_core_mt fp_div_pipe rows per stage
    parameter integer STEP_BUDGET    = 65535     // node records one ray may visit
) ();
    `include "rt_protocol.vh"

    localparam integer RAY_W = RAY_BYTES * 8;
    localparam integer HIT_W = HIT_BYTES * 8;
    localparam integer NAW   = $clog2(NODE_WORDS_CAP);
    localparam integer TAW   = $clog2(TRI_WORDS_CAP);
    localparam integer RIW   = $clog2(MAX_RAYS) + 1;

    generate
        if (CORE != 0 && CORE != 1) begin : g_bad_core
            rtunit_param_error_bench_top_unknown_core u_err();
        end
        if ((1 << NAW) != NODE_WORDS_CAP || (1 << TAW) != TRI_WORDS_CAP) begin : g_bad_cap
            rtunit_param_error_bench_top_capacity_not_power_of_two u_err();
        end
    endgenerate

    reg clk;
    reg rst;
    initial begin
        clk = 1'b0;
        forever #5 clk = ~clk;
    end

    reg [RAY_W-1:0] rays [0:MAX_RAYS-1];
    reg [8*512-1:0] rays_file, out_file, node_file, tri_file;
    integer         n_rays, fout;

    // ---------------------------------------------------------------- scene upload
    reg  [31:0]    nimg [0:NODE_WORDS_CAP-1];
    reg  [31:0]    timg [0:TRI_WORDS_CAP-1];
    localparam integer LOAD_N = (NODE_WORDS_CAP > TRI_WORDS_CAP) ? NODE_WORDS_CAP : TRI_WORDS_CAP;
    reg            loading;
    reg  [31:0]    ld_q;
    wire           core_rst = rst || loading;
    wire           nwe = loading && (ld_q < NODE_WORDS_CAP);
    wire           twe = loading && (ld_q < TRI_WORDS_CAP);
    wire [NAW-1:0] nwaddr = ld_q[NAW-1:0];
    wire [TAW-1:0] twaddr = ld_q[TAW-1:0];
    wire [31:0]    nwdata = nimg[nwaddr];
    wire [31:0]    twdata = timg[twaddr];
    always @(posedge clk) begin
        if (rst) begin
            ld_q    <= 32'd0;
            loading <= 1'b1;
        end else if (loading) begin
            ld_q    <= ld_q + 32'd1;
            loading <= (ld_q + 32'd1 < LOAD_N);
        end
    end

    // ---------------------------------------------------------------- ray source, hit sink
    reg  [RIW-1:0]   sent_q, got_q;
    wire             ray_valid = !core_rst && (sent_q < n_rays[RIW-1:0]);
    wire             ray_ready;
    wire [RAY_W-1:0] ray_data  = rays[sent_q[RIW-2:0]];
    wire             hit_valid;
    wire [HIT_W-1:0] hit_data;

    // ---------------------------------------------------------------- optional stalls
    integer bp_pct, mstall_pct, seed;
    reg     hit_ready, mem_stall;
    always @(posedge clk) begin
        hit_ready <= ($urandom % 100) >= bp_pct;
        mem_stall <= ($urandom % 100) < mstall_pct;
    end

    // ---------------------------------------------------------------- core + memories + probes
    wire busy, nvis, ttest;
    wire in_setup, in_box, in_tri;      // what the core is doing this cycle
    generate
        if (CORE == 0) begin : g_seq
            wire           nreq_valid, nreq_ready, nresp_valid;
            wire [NAW-1:0] nreq_addr;
            wire [31:0]    nresp_data;
            wire           treq_valid, treq_ready, tresp_valid;
            wire [TAW-1:0] treq_addr;
            wire [31:0]    tresp_data;
            scene_ram #(.WORDS(NODE_WORDS_CAP), .AW(NAW)) u_nodes (
                .clk(clk), .rst(core_rst), .rd_waddr_i(1'b0),
                .we_i(nwe), .waddr_i(nwaddr), .wdata_i(nwdata),
                .req_valid_i(nreq_valid && !mem_stall), .req_ready_o(nreq_ready),
                .req_addr_i(nreq_addr),
                .resp_valid_o(nresp_valid), .resp_data_o(nresp_data)
            );
            scene_ram #(.WORDS(TRI_WORDS_CAP), .AW(TAW)) u_tris (
                .clk(clk), .rst(core_rst), .rd_waddr_i(1'b0),
                .we_i(twe), .waddr_i(twaddr), .wdata_i(twdata),
                .req_valid_i(treq_valid && !mem_stall), .req_ready_o(treq_ready),
                .req_addr_i(treq_addr),
                .resp_valid_o(tresp_valid), .resp_data_o(tresp_data)
            );
            rt_core #(.EXP_W(EXP_W), .MAN_W(MAN_W), .NODE_AW(NAW), .TRI_AW(TAW),
                      .STACK_DEPTH(STACK_DEPTH), .ADD_STAGES(ADD_STAGES),
                      .MUL_STAGES(MUL_STAGES), .INTERSECTOR(INTERSECTOR), .TRI_RF(TRI_RF),
                      .QBOX(QBOX), .STEP_BUDGET(STEP_BUDGET)) u_core (
                .clk(clk), .rst(core_rst),
                .ray_valid_i(ray_valid), .ray_ready_o(ray_ready), .ray_data_i(ray_data),
                .hit_valid_o(hit_valid), .hit_ready_i(hit_ready), .hit_data_o(hit_data),
                .node_req_valid_o(nreq_valid), .node_req_ready_i(nreq_ready && !mem_stall),
                .node_req_addr_o(nreq_addr), .node_resp_valid_i(nresp_valid),
                .node_resp_data_i(nresp_data),
                .tri_req_valid_o(treq_valid), .tri_req_ready_i(treq_ready && !mem_stall),
                .tri_req_addr_o(treq_addr), .tri_resp_valid_i(tresp_valid),
                .tri_resp_data_i(tresp_data),
                .busy_o(busy), .node_visit_o(nvis), .tri_test_o(ttest)
            );
            // rt_core's phases, from its state register (the one place that knows them)
            assign in_setup = (u_core.state_q == u_core.S_SETUP);
            assign in_box   = (u_core.state_q == u_core.S_FETCH) ||
                              (u_core.state_q == u_core.S_BOXWAIT);
            assign in_tri   = (u_core.state_q == u_core.S_TRI_FETCH) ||
                              (u_core.state_q == u_core.S_TRI_WAIT);
        end else begin : g_mt
            localparam integer CW = $clog2(N_CTX);
            localparam integer IW = META_INDEX_BITS;
            wire               nreq_valid, nreq_ready, nresp_valid, nresp_ready;
            wire [IW-1:0]      nreq_index;
            wire [CW-1:0]      nreq_tag, nresp_tag;
            wire [((QBOX == 1) ? QNODE_WORDS : NODE_WORDS)*32-1:0] nresp_data;
            wire               treq_valid, treq_ready, tresp_valid, tresp_ready;
            wire [IW-1:0]      treq_index;
            wire [CW:0]        treq_tag, tresp_tag;
            wire [TRI_WORDS*32-1:0] tresp_data;
            localparam integer NRW = (QBOX == 1) ? QNODE_WORDS : NODE_WORDS;   // node record
            localparam integer NHW = (QBOX == 1) ? QHEADER_WORDS : 0;          // header words
            localparam integer NCAP = (NODE_WORDS_CAP - NHW) / NRW;
            wire [((NHW > 0) ? NHW : 1)*32-1:0] nhdr;
            wire [QHEADER_WORDS*32-1:0]          core_hdr;
            if (QBOX == 1) begin : g_hdr
                assign core_hdr = nhdr;
            end else begin : g_nohdr
                assign core_hdr = {(QHEADER_WORDS*32){1'b0}};
            end
            rt_rec_bram #(.REC_WORDS(NRW), .HDR_WORDS(NHW), .CAP(NCAP), .AW(NAW), .IDX_W(IW),
                          .TAG_W(CW)) u_nodes (
                .clk(clk), .rst(core_rst), .rd_waddr_i(1'b0),
                .we_i(nwe && nwaddr < NHW + NCAP * NRW),
                .waddr_i(nwaddr), .wdata_i(nwdata), .rdata_o(),
                .req_valid_i(nreq_valid && !mem_stall), .req_ready_o(nreq_ready),
                .req_index_i(nreq_index),
                .req_tag_i(nreq_tag), .resp_valid_o(nresp_valid), .resp_ready_i(nresp_ready),
                .resp_data_o(nresp_data), .resp_tag_o(nresp_tag),
                .wrd_valid_i(1'b0), .wrd_ready_o(), .wrd_addr_i({NAW{1'b0}}), .wrd_valid_o(),
                .wrd_data_o(), .hdr_o(nhdr)
            );
            rt_rec_bram #(.REC_WORDS(TRI_WORDS), .HDR_WORDS(0),
                          .CAP(TRI_WORDS_CAP / TRI_WORDS), .AW(TAW), .IDX_W(IW),
                          .TAG_W(CW + 1)) u_tris (
                .clk(clk), .rst(core_rst), .rd_waddr_i(1'b0),
                .we_i(twe && twaddr < (TRI_WORDS_CAP / TRI_WORDS) * TRI_WORDS),
                .waddr_i(twaddr), .wdata_i(twdata), .rdata_o(),
                .req_valid_i(treq_valid && !mem_stall), .req_ready_o(treq_ready),
                .req_index_i(treq_index),
                .req_tag_i(treq_tag), .resp_valid_o(tresp_valid), .resp_ready_i(tresp_ready),
                .resp_data_o(tresp_data), .resp_tag_o(tresp_tag),
                .wrd_valid_i(1'b0), .wrd_ready_o(), .wrd_addr_i({TAW{1'b0}}), .wrd_valid_o(),
                .wrd_data_o(), .hdr_o()
            );
            rt_core_mt #(.EXP_W(EXP_W), .MAN_W(MAN_W), .N_CTX(N_CTX),
                         .STACK_DEPTH(STACK_DEPTH), .ADD_STAGES(ADD_STAGES),
                         .MUL_STAGES(MUL_STAGES), .DIV_ROWS(DIV_ROWS),
                         .BOX_FOLD(BOX_FOLD), .TRI_FOLD(TRI_FOLD),
                         .INTERSECTOR(INTERSECTOR), .QBOX(QBOX), .STEP_BUDGET(STEP_BUDGET),
                         .RAY_W(RAY_W), .HIT_W(HIT_W), .NREC_W(NRW * 32),
                         .TREC_W(TRI_WORDS * 32), .IDX_W(IW)) u_core (
                .clk(clk), .rst(core_rst),
                .ray_valid_i(ray_valid), .ray_ready_o(ray_ready), .ray_data_i(ray_data),
                .hit_valid_o(hit_valid), .hit_ready_i(hit_ready), .hit_data_o(hit_data),
                .hit_rec_o(),
                .node_req_valid_o(nreq_valid), .node_req_ready_i(nreq_ready && !mem_stall),
                .node_req_index_o(nreq_index), .node_req_tag_o(nreq_tag),
                .node_resp_valid_i(nresp_valid), .node_resp_ready_o(nresp_ready),
                .node_resp_data_i(nresp_data), .node_resp_tag_i(nresp_tag),
                .node_hdr_i(core_hdr),
                .tri_req_valid_o(treq_valid), .tri_req_ready_i(treq_ready && !mem_stall),
                .tri_req_index_o(treq_index), .tri_req_tag_o(treq_tag),
                .tri_resp_valid_i(tresp_valid), .tri_resp_ready_o(tresp_ready),
                .tri_resp_data_i(tresp_data), .tri_resp_tag_i(tresp_tag),
                .busy_o(busy), .node_visit_o(nvis), .tri_test_o(ttest),
                .setup_busy_o(in_setup), .box_busy_o(in_box), .tri_busy_o(in_tri)
            );
        end
    endgenerate

    // ---------------------------------------------------------------- counters
    longint cycles_q, busy_q, visits_q, tests_q, setup_q, box_q, tri_q;
    always @(posedge clk) begin
        if (core_rst) begin
            sent_q   <= {RIW{1'b0}};
            got_q    <= {RIW{1'b0}};
            cycles_q <= 0;
            busy_q   <= 0;
            visits_q <= 0;
            tests_q  <= 0;
            setup_q  <= 0;
            box_q    <= 0;
            tri_q    <= 0;
        end else begin
            cycles_q <= cycles_q + 1;
            if (busy) busy_q <= busy_q + 1;
            if (nvis) visits_q <= visits_q + 1;
            if (ttest) tests_q <= tests_q + 1;
            if (in_setup) setup_q <= setup_q + 1;
            if (in_box) box_q <= box_q + 1;
            if (in_tri) tri_q <= tri_q + 1;
            if (ray_valid && ray_ready) sent_q <= sent_q + {{(RIW-1){1'b0}}, 1'b1};
            if (hit_valid && hit_ready) begin
                $fwrite(fout, "%0h\n", hit_data);
                got_q <= got_q + {{(RIW-1){1'b0}}, 1'b1};
                if (got_q + 1 == n_rays[RIW-1:0]) begin
                    $fwrite(fout, "stats cycles %0d busy %0d visits %0d tests %0d setup %0d box %0d tri %0d\n",
                            cycles_q + 1, busy_q + (busy ? 1 : 0), visits_q, tests_q,
                            setup_q, box_q, tri_q);
                    $fclose(fout);
                    $finish;
                end
            end
        end
    end

    initial begin
        if (!$value$plusargs("rays=%s", rays_file)) $fatal(1, "need +rays");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("nodes=%s", node_file)) $fatal(1, "need +nodes");
        if (!$value$plusargs("tris=%s", tri_file)) $fatal(1, "need +tris");
        if (!$value$plusargs("n=%d", n_rays)) $fatal(1, "need +n");
        if (n_rays < 1 || n_rays > MAX_RAYS) $fatal(1, "+n out of range");
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (!$value$plusargs("mstall=%d", mstall_pct)) mstall_pct = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        void'($urandom(seed));
        $readmemh(rays_file, rays, 0, n_rays - 1);
        $readmemh(node_file, nimg);
        $readmemh(tri_file, timg);
        fout = $fopen(out_file, "w");
        rst = 1'b1;
        repeat (4) @(posedge clk);
        rst = 1'b0;
    end
endmodule
`default_nettype wire
