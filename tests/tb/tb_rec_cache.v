`timescale 1ns/1ps
`default_nettype none
// tb_rec_cache: rt_rec_cache over sdram_ctrl over the timing-checking sdram_model.
//
// Input lines (72 bits): {gap[7:0], kind[3:0], 4'b0, addr_or_index[23:0], data[31:0]}; gap =
// idle cycles before the item is offered. kind 0: upload write (word address, data), one per
// cycle at most; kind 1: record request (index; tag = request ordinal mod 2^TAG_W); kind 2:
// barrier (wait until every response is taken and the cache is not busy); kind 3: a flush_i
// pulse (ABORT); kind 4: MEMCRC read-back of `data` words from `addr` on, as cmd_exec reads
// (mrd_i high, wait for mrd_ready_o, then one word per 5 cycles, logged "M word"). Responses are taken with resp_ready low on a random bp percent of cycles.
// Output: "A n" per request accepted (n = ordinal), "R tag data" per response (data in hex,
// REC_WORDS*32 bits), "F" at a flush, then "hits H", "misses M", "errors E" (SDRAM model
// violations), "overflow O", "span C" (cycles from the first request to the last response),
// "cycles N"; "timeout" if the run stalls. Plusargs: in, out, n, seed, bp.
module tb_rec_cache;
    parameter integer CLOCK_HZ  = 100_000_000;
    parameter integer REC_WORDS = 14;
    parameter integer HDR_WORDS = 0;
    parameter integer LINES     = 32;
    parameter integer PIN       = 8;
    parameter integer MISSES    = 4;
    parameter integer RESP_DEPTH = 8;
    parameter integer MEM_AW    = 16;
    localparam integer ROW_W = 13, COL_W = 9, BANK_W = 2;
    localparam integer SD_AW = ROW_W + BANK_W + COL_W - 1;
    localparam integer AW = 20, IDX_W = 16, TAG_W = 8;
    localparam integer REC_W = REC_WORDS * 32;
    localparam integer MAXN = 1 << 17;
    localparam integer HALF_PS = 500_000_000 / (CLOCK_HZ / 1000);
    localparam integer T_INIT_NS = 2000;

    reg clk = 1'b0;
    always #(HALF_PS * 1ps) clk = ~clk;

    reg rst = 1'b1;
    reg flush = 1'b0;
    reg we = 1'b0;
    reg [AW-1:0] waddr = 0;
    reg [31:0] wdata = 0;
    reg req_valid = 1'b0;
    wire req_ready;
    reg [IDX_W-1:0] req_index = 0;
    reg [TAG_W-1:0] req_tag = 0;
    wire resp_valid;
    reg resp_ready = 1'b0;
    wire [REC_W-1:0] resp_data;
    wire [TAG_W-1:0] resp_tag;
    wire [HDR_WORDS*32+31:0] hdr;
    wire wovf, hit, miss, busy;
    reg mrd = 1'b0;
    reg [AW-1:0] maddr = 0;
    wire mrd_ready;
    wire [31:0] mrd_data;

    wire sd_req_valid, sd_req_ready, sd_req_write, sd_rsp_valid, sd_rsp_ready;
    wire [SD_AW-1:0] sd_req_addr;
    wire [31:0] sd_req_wdata, sd_rsp_data;
    wire init_done;

    rt_rec_cache #(.REC_WORDS(REC_WORDS), .HDR_WORDS(HDR_WORDS), .AW(AW), .IDX_W(IDX_W),
                   .TAG_W(TAG_W), .LINES(LINES), .PIN(PIN), .MISSES(MISSES),
                   .RESP_DEPTH(RESP_DEPTH), .SD_AW(SD_AW), .BASE(0)) dut (
        .clk(clk), .rst(rst), .flush_i(flush),
        .we_i(we), .waddr_i(waddr), .wdata_i(wdata), .wr_overflow_o(wovf),
        .mrd_i(mrd), .maddr_i(maddr), .mrd_ready_o(mrd_ready), .mrd_data_o(mrd_data),
        .req_valid_i(req_valid), .req_ready_o(req_ready), .req_index_i(req_index),
        .req_tag_i(req_tag), .resp_valid_o(resp_valid), .resp_ready_i(resp_ready),
        .resp_data_o(resp_data), .resp_tag_o(resp_tag), .hdr_o(hdr),
        .sd_req_valid_o(sd_req_valid), .sd_req_ready_i(sd_req_ready),
        .sd_req_addr_o(sd_req_addr), .sd_req_write_o(sd_req_write),
        .sd_req_wdata_o(sd_req_wdata), .sd_rsp_valid_i(sd_rsp_valid),
        .sd_rsp_ready_o(sd_rsp_ready), .sd_rsp_data_i(sd_rsp_data),
        .hit_o(hit), .miss_o(miss), .busy_o(busy));

    wire cke, csn, rasn, casn, wen, ctl_oe, mdl_oe, mdl_init;
    wire [BANK_W-1:0] ba;
    wire [ROW_W-1:0] a;
    wire [1:0] dqm;
    wire [ROW_W+BANK_W+6:0] cmd;     // the command bus (rtl/mem/sdram_timing.vh)
    assign {dqm, a, ba, csn, rasn, casn, wen, cke} = cmd;
    wire [15:0] ctl_dq, mdl_dq;
    wire [31:0] errors, refreshes;

    sdram_ctrl #(.CLOCK_HZ(CLOCK_HZ), .ROW_W(ROW_W), .COL_W(COL_W), .BANK_W(BANK_W),
                 .T_INIT_NS(T_INIT_NS)) u_ctrl (
        .clk(clk), .rst(rst), .init_done_o(init_done),
        .req_valid_i(sd_req_valid), .req_ready_o(sd_req_ready), .req_addr_i(sd_req_addr),
        .req_write_i(sd_req_write), .req_wdata_i(sd_req_wdata), .req_mask_i(4'hF),
        .rsp_valid_o(sd_rsp_valid), .rsp_ready_i(sd_rsp_ready), .rsp_rdata_o(sd_rsp_data),
        .sdram_cmd_o(cmd),
        .sdram_dq_o(ctl_dq), .sdram_dq_oe_o(ctl_oe), .sdram_dq_i(mdl_dq));

    sdram_model #(.CLOCK_HZ(CLOCK_HZ), .ROW_W(ROW_W), .COL_W(COL_W), .BANK_W(BANK_W),
                  .MEM_AW(MEM_AW), .T_INIT_NS(T_INIT_NS)) u_mdl (
        .clk(clk), .cke(cke), .csn(csn), .rasn(rasn), .casn(casn), .wen(wen), .ba(ba), .a(a),
        .dqm(dqm), .dq_i(ctl_dq), .dq_oe_i(ctl_oe), .dq_o(mdl_dq), .dq_oe_o(mdl_oe),
        .errors_o(errors), .refreshes_o(refreshes), .init_done_o(mdl_init));

    reg [71:0] stim [0:MAXN-1];
    reg [1023:0] in_path, out_path;
    integer n, seed, bp, fd, idx, gap, nreq, nacc, nresp, cycle, first, last, tail, nhit, nmiss;
    reg [3:0] kind;
    integer m_left, m_phase;

    initial begin
        if (!$value$plusargs("in=%s", in_path)) $fatal(1, "+in= missing");
        if (!$value$plusargs("out=%s", out_path)) $fatal(1, "+out= missing");
        if (!$value$plusargs("n=%d", n)) n = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("bp=%d", bp)) bp = 0;
        $readmemh(in_path, stim, 0, n - 1);
        fd = $fopen(out_path, "w");
        idx = 0; nreq = 0; nacc = 0; nresp = 0; cycle = 0; first = -1; last = 0; tail = 0;
        nhit = 0; nmiss = 0; m_left = 0; m_phase = 0;
        gap = (n > 0) ? stim[0][71:64] : 0;
        repeat (4) @(posedge clk);
        rst <= 1'b0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            cycle = cycle + 1;
            we <= 1'b0;
            flush <= 1'b0;
            if (hit) nhit = nhit + 1;
            if (miss) nmiss = nmiss + 1;
            if (resp_valid && resp_ready) begin
                $fwrite(fd, "R %0d %0x\n", resp_tag, resp_data);
                nresp = nresp + 1;
                last = cycle;
            end
            resp_ready <= ($unsigned($random(seed)) % 100) >= bp;
            if (req_valid && req_ready) begin
                if (first < 0) first = cycle;
                $fwrite(fd, "A %0d\n", nacc);
                nacc = nacc + 1;
                idx = idx + 1;
                gap = (idx < n) ? stim[idx][71:64] : 0;
                req_valid <= 1'b0;
            end
            if (m_left > 0) begin                 // MEMCRC read-back in progress
                if (mrd_ready || m_phase > 0) begin
                    m_phase = m_phase + 1;
                    if (m_phase == 2) $fwrite(fd, "M %08x\n", mrd_data);
                    if (m_phase == 5) begin
                        m_phase = 0;
                        m_left = m_left - 1;
                        maddr <= maddr + 1'b1;
                        if (m_left == 0) mrd <= 1'b0;
                    end
                end
            end else if ((!req_valid || req_ready) && init_done && idx < n && !mrd) begin
                kind = stim[idx][63:60];
                if (gap > 0) begin
                    gap = gap - 1;
                    req_valid <= 1'b0;
                end else if (kind == 4'd1) begin
                    req_valid <= 1'b1;
                    req_index <= stim[idx][32 +: IDX_W];
                    req_tag   <= nreq[TAG_W-1:0];
                    nreq = nreq + 1;
                end else begin
                    req_valid <= 1'b0;
                    if (kind == 4'd0) begin
                        we    <= 1'b1;
                        waddr <= stim[idx][32 +: AW];
                        wdata <= stim[idx][31:0];
                    end else if (kind == 4'd4) begin
                        mrd <= 1'b1;
                        maddr <= stim[idx][32 +: AW];
                        m_left = stim[idx][31:0];
                        m_phase = 0;
                    end else if (kind == 4'd3) begin
                        flush <= 1'b1;
                        $fwrite(fd, "F\n");
                    end
                    if (kind != 4'd2 || (dut.owed_q == 0 && !busy && !we && !flush)) begin
                        idx = idx + 1;
                        gap = (idx < n) ? stim[idx][71:64] : 0;
                    end
                end
            end
            if (idx >= n && !busy && dut.owed_q == 0 && !req_valid) begin
                tail = tail + 1;
                if (tail == 200) begin
                    $fwrite(fd, "hdr %0d\n", hdr);
                    $fwrite(fd, "hits %0d\nmisses %0d\nerrors %0d\noverflow %0d\nspan %0d\ncycles %0d\n",
                            nhit, nmiss, errors, wovf, last - first, cycle);
                    $fclose(fd);
                    $finish;
                end
            end
            if (cycle > 100_000 + 400 * n) begin
                $fwrite(fd, "timeout\n");
                $fclose(fd);
                $finish;
            end
        end
    end
endmodule
`default_nettype wire
