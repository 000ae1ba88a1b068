// Testbench for rt_frontend as a unit: a scripted host on the UART pins and a model of the
// core side (ray queue, a toy core, hit queue), everything observable logged for Python.
//
// +in: one 32-bit hex word per line, a host script:
//   0000_00BB  send byte BB on uart_rx_i (8N1 at CLKS_PER_BIT, back to back)
//   1NNN_NNNN  wait until the front end has taken N results from the hit queue (credit gate)
//   2NNN_NNNN  wait N cycles
//   3000_0000  wait until everything is quiet (idle_o, queues empty, core idle)
//   4000_000S  stall the core (S = 1: it stops taking rays) or let it run (S = 0)
//   5NNN_NNNN  wait until the line buffer has sent N frames (LINE, LINE_ACK, ERROR; FRAME_UNIT = 1)
// With FRAME_UNIT = 1 a toy frame unit writes the pixels of each accepted FRAME (frame_go_o)
// in row order into the line buffer, a pixel a cycle at random (only rows below
// row_limit_o), rgb = toy_rgb(x, y, seed of the FRAME), pulsing fray_primary_i per pixel and
// fray_shadow_i per pixel with x ^ y odd; the tables are memories read for MEMCRC.
// Core side: rays go into a sync_fifo of RAY_QUEUE entries; the toy core takes one ray at a
// time (random acceptance, +corebp percent refusal), waits 1..+lat cycles, and pushes a result
// computed from the ray (below) into a sync_fifo of HIT_QUEUE entries whose count_o drives
// hits_avail_i. Each result pulses node_visit_i once and tri_test_i when the id is odd;
// core_busy_i is high while a ray is in the core.
//   result: id, flags = {7'b0, ray.flags[0] ^ id[0]}, t = ox ^ dx, u = oy + dy, v = oz - dz,
//           prim = tmin ^ tmax ^ id, nodes = id[15:0] + 1, tris = ray.flags * 3
// +out events (decimal cycles, hex data):
//   tx C L        uart_tx_o changed to L (first line: level at cycle 0)
//   mem C S A D   scene memory write: sel, word address, data
//   tbl C T A D   table write: mem_tbl_o, word address, data
//   go C CFG      frame_go_o with frame_cfg_o (hex)
//   ray C W       ray word W (296 bits) left the front end
//   ovf C         rx_overflow_o rose
//   end C R H N T I   last cycle: rays, results, node pulses, tri pulses, idle_o
//   timeout C     the script did not finish in time
`timescale 1ns/1ps
module tb_rt_frontend;
    parameter integer CLKS_PER_BIT = 4;
    parameter integer CLOCK_HZ     = 48000000;
    parameter integer BAUD         = 12000000;
    parameter integer EXP_W        = 8;
    parameter integer MAN_W        = 23;
    parameter integer INTERSECTOR  = 0;
    parameter integer STACK_DEPTH  = 24;
    parameter integer NODE_CAP     = 20;
    parameter integer TRI_CAP      = 30;
    parameter integer RAY_QUEUE    = 32;
    parameter integer HIT_QUEUE    = 8;
    parameter [127:0] NAME         = "tb-frontend";
    parameter integer FRAME_UNIT   = 0;
    localparam integer CFG_W = 8 * (47 + 48);   // frame_req + camera bytes
    localparam integer TMAT_N = (TRI_CAP + 3) / 4;
    localparam integer RQC = $clog2(RAY_QUEUE) + 1;
    localparam integer HQC = $clog2(HIT_QUEUE) + 1;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [31:0] items [0:(1<<20)-1];
    integer n_items, seed, corebp, lat_max, fout, pos, cyc, limit;
    reg [8*256-1:0] in_file, out_file;

    // ---------------- DUT ----------------
    reg          rx_line;
    wire         tx_line;
    wire         ray_valid, ray_ready;
    wire [295:0] ray_data;
    wire         hit_valid, hit_ready;
    wire [199:0] hit_data;
    wire [15:0]  hits_avail;
    wire         mem_we, mem_sel;
    wire [31:0]  mem_addr, mem_wdata;
    reg          core_busy, node_visit, tri_test;
    wire         idle, rx_overflow;
    wire         abort, mrd;
    reg          in_core;
    // scene memories for MEMCRC reads (what the WRITEs put there), read a cycle later
    reg  [31:0]  node_m [0:NODE_CAP*14-1];
    reg  [31:0]  tri_m [0:TRI_CAP*13-1];
    reg  [31:0]  node_rd, tri_rd;
    integer      mi;
    initial begin
        for (mi = 0; mi < NODE_CAP*14; mi = mi + 1) node_m[mi] = 32'd0;
        for (mi = 0; mi < TRI_CAP*13; mi = mi + 1) tri_m[mi] = 32'd0;
    end
    always @(posedge clk) begin
        if (mem_we && !mem_sel) node_m[mem_addr] <= mem_wdata;
        if (mem_we && mem_sel) tri_m[mem_addr] <= mem_wdata;
        node_rd <= (mem_addr < NODE_CAP*14) ? node_m[mem_addr] : 32'hDEADBEEF;
        tri_rd  <= (mem_addr < TRI_CAP*13) ? tri_m[mem_addr] : 32'hDEADBEEF;
    end

    function [23:0] toy_rgb;
        input [15:0] x, y;
        input [31:0] sd;
        begin
            toy_rgb = {x[7:0] ^ y[7:0] ^ sd[23:16], y[7:0] + sd[15:8], x[7:0] + sd[7:0] + y[15:8]};
        end
    endfunction
    wire             frame_go, frame_active, pix_ready, tbl_we;
    wire [CFG_W-1:0] frame_cfg;
    wire [15:0]      row_limit;
    wire [1:0]       mem_tbl;
    reg              pix_valid, fray_p, fray_s, f_on;
    reg  [15:0]      pix_x, pix_y, f_w, f_h;
    reg  [31:0]      f_seed, tbl_rd;
    integer          n_lbf;

    rt_frontend #(
        .CLKS_PER_BIT(CLKS_PER_BIT), .CLOCK_HZ(CLOCK_HZ), .BAUD(BAUD), .EXP_W(EXP_W),
        .MAN_W(MAN_W), .INTERSECTOR(INTERSECTOR), .STACK_DEPTH(STACK_DEPTH),
        .NODE_CAP(NODE_CAP), .TRI_CAP(TRI_CAP), .RAY_QUEUE(RAY_QUEUE), .HIT_QUEUE(HIT_QUEUE),
        .NAME(NAME), .FRAME_UNIT(FRAME_UNIT)
    ) dut (
        .clk(clk), .rst(rst), .uart_rx_i(rx_line), .uart_tx_o(tx_line),
        .ray_valid_o(ray_valid), .ray_ready_i(ray_ready), .ray_data_o(ray_data),
        .hit_valid_i(hit_valid), .hit_ready_o(hit_ready), .hit_data_i(hit_data),
        .hits_avail_i(hits_avail),
        .mem_we_o(mem_we), .mem_sel_o(mem_sel), .mem_addr_o(mem_addr), .mem_wdata_o(mem_wdata),
        .abort_o(abort), .mrd_o(mrd), .core_idle_i(!in_core),
        .node_rdata_i(node_rd), .tri_rdata_i(tri_rd),
        .core_busy_i(core_busy), .node_visit_i(node_visit), .tri_test_i(tri_test),
        .cache_i(4'd0),
        .frame_go_o(frame_go), .frame_cfg_o(frame_cfg), .frame_active_o(frame_active),
        .row_limit_o(row_limit), .pix_valid_i(pix_valid), .pix_ready_o(pix_ready),
        .pix_x_i(pix_x), .pix_y_i(pix_y), .pix_rgb_i(toy_rgb(pix_x, pix_y, f_seed)),
        .fray_primary_i(fray_p), .fray_shadow_i(fray_s),
        .tbl_we_o(tbl_we), .mem_tbl_o(mem_tbl), .tbl_rdata_i(tbl_rd),
        .idle_o(idle), .rx_overflow_o(rx_overflow)
    );

    // ---------------- toy frame unit and tables ----------------
    reg  [31:0]      mat_m [0:256*8-1];
    reg  [31:0]      light_m [0:8*16-1];
    reg  [31:0]      tmat_m [0:TMAT_N-1];
    initial begin
        for (mi = 0; mi < 256*8; mi = mi + 1) mat_m[mi] = 32'd0;
        for (mi = 0; mi < 8*16; mi = mi + 1) light_m[mi] = 32'd0;
        for (mi = 0; mi < TMAT_N; mi = mi + 1) tmat_m[mi] = 32'd0;
        pix_valid = 0; fray_p = 0; fray_s = 0; f_on = 0; pix_x = 0; pix_y = 0;
        f_w = 0; f_h = 0; f_seed = 0; n_lbf = 0;
    end
    always @(posedge clk) begin
        if (tbl_we && mem_tbl == 2'd1) mat_m[mem_addr] <= mem_wdata;
        if (tbl_we && mem_tbl == 2'd2) light_m[mem_addr] <= mem_wdata;
        if (tbl_we && mem_tbl == 2'd3) tmat_m[mem_addr] <= mem_wdata;
        tbl_rd <= (mem_tbl == 2'd1) ? ((mem_addr < 256*8) ? mat_m[mem_addr] : 32'hDEADBEEF) :
                  (mem_tbl == 2'd2) ? ((mem_addr < 8*16) ? light_m[mem_addr] : 32'hDEADBEEF) :
                  ((mem_addr < TMAT_N) ? tmat_m[mem_addr] : 32'hDEADBEEF);
    end
    generate
        if (FRAME_UNIT != 0) begin : g_lbf
            always @(posedge clk)
                if (dut.rsp_valid && dut.rsp_ready && dut.rsp_last && dut.g_frame.arb_lb)
                    n_lbf = n_lbf + 1;
        end
    endgenerate
    // the toy frame unit: pixels in row order, valid held until taken
    always @(posedge clk) begin
        fray_p <= 1'b0;
        fray_s <= 1'b0;
        if (frame_go) begin
            f_on  <= 1'b1;
            f_w   <= frame_cfg[0 +: 16];
            f_h   <= frame_cfg[16 +: 16];
            f_seed <= frame_cfg[64 +: 32];
            pix_x <= 16'd0;
            pix_y <= 16'd0;
            pix_valid <= 1'b0;
        end else if (abort) begin
            f_on <= 1'b0;
            pix_valid <= 1'b0;
        end else if (pix_valid) begin
            if (pix_ready) begin
                pix_valid <= 1'b0;
                fray_p <= 1'b1;
                fray_s <= pix_x[0] ^ pix_y[0];
                if (pix_x + 16'd1 == f_w) begin
                    pix_x <= 16'd0;
                    pix_y <= pix_y + 16'd1;
                    if (pix_y + 16'd1 == f_h) f_on <= 1'b0;
                end else begin
                    pix_x <= pix_x + 16'd1;
                end
            end
        end else if (f_on && pix_y < row_limit && ($urandom % 4) != 0) begin
            pix_valid <= 1'b1;
        end
    end

    // ---------------- core side ----------------
    wire           rq_valid;
    reg            rq_ready;
    wire [295:0]   rq_data;
    wire [RQC-1:0] rq_count;
    reg            hq_valid;
    wire           hq_ready;
    reg  [199:0]   hq_data;
    wire [HQC-1:0] hq_count;

    sync_fifo #(.WIDTH(296), .DEPTH(RAY_QUEUE)) u_rq (
        .clk(clk), .rst(rst || abort), .in_valid_i(ray_valid), .in_ready_o(ray_ready),
        .in_data_i(ray_data), .out_valid_o(rq_valid), .out_ready_i(rq_ready),
        .out_data_o(rq_data), .count_o(rq_count)
    );
    sync_fifo #(.WIDTH(200), .DEPTH(HIT_QUEUE)) u_hq (
        .clk(clk), .rst(rst || abort), .in_valid_i(hq_valid), .in_ready_o(hq_ready),
        .in_data_i(hq_data), .out_valid_o(hit_valid), .out_ready_i(hit_ready),
        .out_data_o(hit_data), .count_o(hq_count)
    );
    assign hits_avail = {{(16 - HQC){1'b0}}, hq_count};

    function [199:0] result_of;
        input [295:0] r;
        reg [31:0] id;
        reg [7:0]  fl;
        reg [15:0] nodes, tris;
        begin
            id    = r[256 +: 32];
            fl    = r[288 +: 8];
            nodes = id[15:0] + 16'd1;
            tris  = {8'd0, fl} * 16'd3;
            result_of = {tris, nodes, r[192 +: 32] ^ r[224 +: 32] ^ id,
                         r[64 +: 32] - r[160 +: 32], r[32 +: 32] + r[128 +: 32],
                         r[0 +: 32] ^ r[96 +: 32], {7'd0, fl[0] ^ id[0]}, id};
        end
    endfunction

    reg          stall;
    integer      wait_c;
    reg [295:0]  cur;
    integer      n_rays, n_hits, n_nodes, n_tris;

    // ---------------- host side ----------------
    reg [9:0]  sh;          // bits still to send, LSB first
    integer    sh_bits, sh_cnt, quiet;
    reg        last_tx, last_ovf, script_done;

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_items)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("corebp=%d", corebp)) corebp = 0;
        if (!$value$plusargs("lat=%d", lat_max)) lat_max = 1;
        if (!$value$plusargs("limit=%d", limit)) limit = 20000000;
        $readmemh(in_file, items, 0, n_items - 1);
        fout = $fopen(out_file, "w");
        rx_line = 1; core_busy = 0; node_visit = 0; tri_test = 0; rq_ready = 0;
        hq_valid = 0; hq_data = 0; stall = 0; in_core = 0; wait_c = 0; cur = 0;
        n_rays = 0; n_hits = 0; n_nodes = 0; n_tris = 0;
        sh = 10'h3FF; sh_bits = 0; sh_cnt = 0; quiet = 0; pos = 0; cyc = 0;
        last_tx = 1; last_ovf = 0; script_done = 0;
        void'($urandom(seed));
        repeat (3) @(posedge clk);
        rst <= 0;
        $fwrite(fout, "tx 0 1\n");
    end

    wire all_quiet = idle && !rq_valid && (rq_count == 0) && !in_core && !hq_valid &&
                     (sh_bits == 0);

    always @(posedge clk) begin
        if (!rst) begin
            cyc = cyc + 1;
            // ---- observe ----
            if (tx_line != last_tx) begin
                $fwrite(fout, "tx %0d %0d\n", cyc, tx_line);
                last_tx = tx_line;
            end
            if (mem_we) $fwrite(fout, "mem %0d %0d %0x %08x\n", cyc, mem_sel, mem_addr, mem_wdata);
            if (tbl_we) $fwrite(fout, "tbl %0d %0d %0x %08x\n", cyc, mem_tbl, mem_addr, mem_wdata);
            if (frame_go) $fwrite(fout, "go %0d %0x\n", cyc, frame_cfg);
            if (ray_valid && ray_ready) begin
                $fwrite(fout, "ray %0d %074x\n", cyc, ray_data);
                n_rays = n_rays + 1;
            end
            if (hit_valid && hit_ready) n_hits = n_hits + 1;
            if (rx_overflow && !last_ovf) $fwrite(fout, "ovf %0d\n", cyc);
            last_ovf = rx_overflow;

            // ---- toy core ----
            node_visit <= 1'b0;
            tri_test   <= 1'b0;
            if (rq_valid && rq_ready) begin
                in_core = 1;
                cur = rq_data;
                wait_c = 1 + ($urandom % lat_max);
            end
            if (hq_valid && hq_ready) begin
                hq_valid <= 1'b0;
                in_core = 0;
                node_visit <= 1'b1;
                tri_test   <= hq_data[0];
                n_nodes = n_nodes + 1;
                n_tris  = n_tris + (hq_data[0] ? 1 : 0);
            end else if (in_core && !hq_valid) begin
                if (wait_c > 0) wait_c = wait_c - 1;
                if (wait_c == 0) begin
                    hq_valid <= 1'b1;
                    hq_data  <= result_of(cur);
                end
            end
            if (abort) begin          // ABORT: the core and its result are dropped
                in_core = 0;
                hq_valid <= 1'b0;
            end
            core_busy <= in_core;
            rq_ready  <= !in_core && !rq_ready && !stall && !mrd && !abort &&
                         (($urandom % 100) >= corebp);

            // ---- host script ----
            if (sh_bits > 0) begin
                if (sh_cnt == CLKS_PER_BIT - 1) begin
                    sh_cnt = 0;
                    sh_bits = sh_bits - 1;
                    sh = {1'b1, sh[9:1]};
                    rx_line <= (sh_bits > 0) ? sh[0] : 1'b1;
                end else begin
                    sh_cnt = sh_cnt + 1;
                end
            end
            if (sh_bits == 0 && pos < n_items) begin
                case (items[pos][31:28])
                    4'h0: begin
                        sh = {1'b1, items[pos][7:0], 1'b0};
                        sh_bits = 10;
                        sh_cnt = 0;
                        rx_line <= 1'b0;
                        pos = pos + 1;
                    end
                    4'h1: if (n_hits >= items[pos][27:0]) pos = pos + 1;
                    4'h2: begin
                        if (items[pos][27:0] == 0) pos = pos + 1;
                        else items[pos] = items[pos] - 1;
                    end
                    4'h3: begin
                        quiet = all_quiet ? quiet + 1 : 0;
                        if (quiet >= 4) begin
                            quiet = 0;
                            pos = pos + 1;
                        end
                    end
                    4'h4: begin
                        stall <= items[pos][0];
                        pos = pos + 1;
                    end
                    4'h5: if (n_lbf >= items[pos][27:0]) pos = pos + 1;
                    default: $fatal(1, "bad script word %08x", items[pos]);
                endcase
            end
            // done: the script is used up and everything is quiet (or the core was left
            // stalled, as in the overflow test, which ends its script with a wait)
            if (pos >= n_items && !script_done) begin
                quiet = all_quiet ? quiet + 1 : 0;
                if (quiet >= 4 || (stall && sh_bits == 0))
                    script_done = 1;
            end
            if (script_done) begin
                $fwrite(fout, "end %0d %0d %0d %0d %0d %0d\n", cyc, n_rays, n_hits, n_nodes,
                        n_tris, idle);
                $fclose(fout);
                $finish;
            end
            if (cyc > limit) begin
                $fwrite(fout, "timeout %0d\n", cyc);
                $fclose(fout);
                $finish;
            end
        end
    end
endmodule
