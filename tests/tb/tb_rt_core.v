// Testbench for rt_core: scene memories from $readmemh, rays from a hex file (one 296-bit
// record per line), results to a hex file (one 200-bit record per line) plus the cycle count.
// Random gaps on the ray stream, random backpressure on the hit stream and on both memory
// request ports (seeded by +seed).
`timescale 1ns/1ps
module tb_rt_core;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer NODE_WORDS_CAP = 1 << 20;
    parameter integer TRI_WORDS_CAP = 1 << 20;
    parameter integer STACK_DEPTH = 32;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer INTERSECTOR = 0;     // 0 Moller-Trumbore, 1 watertight
    parameter integer TRI_RF = 0;          // rt_tri register file: 0 flip-flops, 1 block RAM
    parameter integer QBOX = 0;            // 1: quantized node records (q16)
    parameter integer STEP_BUDGET = 65535; // node records one ray may visit
    localparam integer NAW = $clog2(NODE_WORDS_CAP);
    localparam integer TAW = $clog2(TRI_WORDS_CAP);

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg  [295:0] rays [0:(1<<20)-1];
    integer n_rays, seed, idle_pct, bp_pct, mem_pct, fout, i, sent, got;
    reg [8*256-1:0] rays_file, out_file, node_file, tri_file;

    reg          ray_valid;
    wire         ray_ready;
    reg  [295:0] ray_data;
    wire         hit_valid;
    reg          hit_ready;
    wire [199:0] hit_data;
    wire         nreq_valid, nreq_ready_ram, treq_valid, treq_ready_ram;
    reg          nreq_gate, treq_gate;
    wire [NAW-1:0] nreq_addr;
    wire [TAW-1:0] treq_addr;
    wire         nresp_valid, tresp_valid;
    wire [31:0]  nresp_data, tresp_data;
    wire         busy, nvis, ttest;

    rt_core #(.EXP_W(EXP_W), .MAN_W(MAN_W), .NODE_AW(NAW), .TRI_AW(TAW),
              .STACK_DEPTH(STACK_DEPTH), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
              .INTERSECTOR(INTERSECTOR), .TRI_RF(TRI_RF), .QBOX(QBOX),
              .STEP_BUDGET(STEP_BUDGET)) dut (
        .clk(clk), .rst(rst),
        .ray_valid_i(ray_valid), .ray_ready_o(ray_ready), .ray_data_i(ray_data),
        .hit_valid_o(hit_valid), .hit_ready_i(hit_ready), .hit_data_o(hit_data),
        .node_req_valid_o(nreq_valid), .node_req_ready_i(nreq_ready_ram && nreq_gate),
        .node_req_addr_o(nreq_addr), .node_resp_valid_i(nresp_valid), .node_resp_data_i(nresp_data),
        .tri_req_valid_o(treq_valid), .tri_req_ready_i(treq_ready_ram && treq_gate),
        .tri_req_addr_o(treq_addr), .tri_resp_valid_i(tresp_valid), .tri_resp_data_i(tresp_data),
        .busy_o(busy), .node_visit_o(nvis), .tri_test_o(ttest)
    );
    scene_ram #(.WORDS(NODE_WORDS_CAP), .AW(NAW)) u_nodes (
        .clk(clk), .rst(rst), .rd_waddr_i(1'b0), .we_i(1'b0), .waddr_i({NAW{1'b0}}), .wdata_i(32'd0),
        .req_valid_i(nreq_valid && nreq_gate), .req_ready_o(nreq_ready_ram), .req_addr_i(nreq_addr),
        .resp_valid_o(nresp_valid), .resp_data_o(nresp_data)
    );
    scene_ram #(.WORDS(TRI_WORDS_CAP), .AW(TAW)) u_tris (
        .clk(clk), .rst(rst), .rd_waddr_i(1'b0), .we_i(1'b0), .waddr_i({TAW{1'b0}}), .wdata_i(32'd0),
        .req_valid_i(treq_valid && treq_gate), .req_ready_o(treq_ready_ram), .req_addr_i(treq_addr),
        .resp_valid_o(tresp_valid), .resp_data_o(tresp_data)
    );

    longint cycles = 0, busy_cycles = 0, visits = 0, tests = 0;
    always @(posedge clk) begin
        cycles <= cycles + 1;
        if (busy) busy_cycles <= busy_cycles + 1;
        if (nvis) visits <= visits + 1;
        if (ttest) tests <= tests + 1;
    end

    initial begin
        if (!$value$plusargs("rays=%s", rays_file)) $fatal(1, "need +rays");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("nodes=%s", node_file)) $fatal(1, "need +nodes");
        if (!$value$plusargs("tris=%s", tri_file)) $fatal(1, "need +tris");
        if (!$value$plusargs("n=%d", n_rays)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (!$value$plusargs("mem=%d", mem_pct)) mem_pct = 0;
        $readmemh(rays_file, rays, 0, n_rays - 1);
        $readmemh(node_file, u_nodes.g_bram.mem);
        $readmemh(tri_file, u_tris.g_bram.mem);
        fout = $fopen(out_file, "w");
        ray_valid = 0; hit_ready = 0; nreq_gate = 1; treq_gate = 1; ray_data = 0;
        sent = 0; got = 0;
        void'($urandom(seed));
        repeat (4) @(posedge clk);
        rst = 0;
    end

    // ray source
    always @(posedge clk) begin
        if (!rst) begin
            if (ray_valid && ray_ready) begin
                sent = sent + 1;
                ray_valid <= 0;
            end
            if ((!ray_valid || ray_ready) && sent < n_rays && ($urandom % 100) >= idle_pct) begin
                ray_valid <= 1;
                ray_data <= rays[sent];
            end
            hit_ready <= ($urandom % 100) >= bp_pct;
            nreq_gate <= ($urandom % 100) >= mem_pct;
            treq_gate <= ($urandom % 100) >= mem_pct;
        end
    end

    // result sink
    always @(posedge clk) begin
        if (!rst && hit_valid && hit_ready) begin
            $fwrite(fout, "%050x\n", hit_data);
            got = got + 1;
            if (got == n_rays) begin
                $fwrite(fout, "cycles %0d busy %0d visits %0d tests %0d\n", cycles, busy_cycles, visits, tests);
                $fclose(fout);
                $finish;
            end
        end
    end
endmodule
