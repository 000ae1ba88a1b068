`timescale 1ns/1ps
`default_nettype none
// tb_sdram: sdram_ctrl driving sdram_model; requests from a hex file, read data to a log.
//
// Each input line is one request, 72 bits: {gap[7:0], 3'b0, write, mask[3:0], addr[23:0],
// wdata[31:0]}; gap = idle cycles before the request is offered. Read responses are taken
// with rsp_ready low on a random bp percent of cycles (plusarg seed). Output: one line per
// read response (data, hex), then "span C" (clock cycles from the first request accepted to
// the last read response), "errors E" (timing/protocol violations seen by the model),
// "refreshes R", "cycles N"; "timeout" if the run stalls.
// Plusargs: in, out, n (requests), seed, bp (0..100).
module tb_sdram;
    parameter integer CLOCK_HZ = 100_000_000;
    parameter integer CAS      = 2;
    parameter integer MEM_AW   = 16;
    localparam integer ROW_W = 13, COL_W = 9, BANK_W = 2;
    localparam integer ADDR_W = ROW_W + BANK_W + COL_W - 1;
    localparam integer MAXN = 1 << 16;
    localparam integer HALF_PS = 500_000_000 / (CLOCK_HZ / 1000);

    reg clk = 1'b0;
    always #(HALF_PS * 1ps) clk = ~clk;

    reg               rst = 1'b1;
    reg               req_valid = 1'b0;
    wire              req_ready;
    reg  [ADDR_W-1:0] req_addr = 0;
    reg               req_write = 1'b0;
    reg  [31:0]       req_wdata = 32'h0;
    reg  [3:0]        req_mask = 4'h0;
    wire              rsp_valid;
    reg               rsp_ready = 1'b0;
    wire [31:0]       rsp_rdata;
    wire              init_done;

    wire              cke, csn, rasn, casn, wen, ctl_oe, mdl_oe;
    wire [BANK_W-1:0] ba;
    wire [ROW_W-1:0]  a;
    wire [1:0]        dqm;
    wire [ROW_W+BANK_W+6:0] cmd;     // the command bus (rtl/mem/sdram_timing.vh)
    assign {dqm, a, ba, csn, rasn, casn, wen, cke} = cmd;
    wire [15:0]       ctl_dq, mdl_dq;
    wire [31:0]       errors, refreshes;
    wire              mdl_init;

    sdram_ctrl #(.CLOCK_HZ(CLOCK_HZ), .CAS(CAS), .ROW_W(ROW_W), .COL_W(COL_W),
                 .BANK_W(BANK_W)) dut (
        .clk(clk), .rst(rst), .init_done_o(init_done),
        .req_valid_i(req_valid), .req_ready_o(req_ready), .req_addr_i(req_addr),
        .req_write_i(req_write), .req_wdata_i(req_wdata), .req_mask_i(req_mask),
        .rsp_valid_o(rsp_valid), .rsp_ready_i(rsp_ready), .rsp_rdata_o(rsp_rdata),
        .sdram_cmd_o(cmd),
        .sdram_dq_o(ctl_dq), .sdram_dq_oe_o(ctl_oe), .sdram_dq_i(mdl_dq));

    sdram_model #(.CLOCK_HZ(CLOCK_HZ), .ROW_W(ROW_W), .COL_W(COL_W), .BANK_W(BANK_W),
                  .MEM_AW(MEM_AW)) mdl (
        .clk(clk), .cke(cke), .csn(csn), .rasn(rasn), .casn(casn), .wen(wen), .ba(ba), .a(a),
        .dqm(dqm), .dq_i(ctl_dq), .dq_oe_i(ctl_oe), .dq_o(mdl_dq), .dq_oe_o(mdl_oe),
        .errors_o(errors), .refreshes_o(refreshes), .init_done_o(mdl_init));

    reg [71:0] stim [0:MAXN-1];
    reg [1023:0] in_path, out_path;
    integer n, seed, bp, fd, idx, gap, nreads, nresp, cycle, first, last, k, tail;

    initial begin
        if (!$value$plusargs("in=%s", in_path)) $fatal(1, "+in= missing");
        if (!$value$plusargs("out=%s", out_path)) $fatal(1, "+out= missing");
        if (!$value$plusargs("n=%d", n)) n = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("bp=%d", bp)) bp = 0;
        $readmemh(in_path, stim, 0, n - 1);
        nreads = 0;
        for (k = 0; k < n; k = k + 1)
            if (!stim[k][60]) nreads = nreads + 1;
        fd = $fopen(out_path, "w");
        idx = 0; nresp = 0; cycle = 0; first = -1; last = 0; tail = 0;
        gap = (n > 0) ? stim[0][71:64] : 0;
        repeat (4) @(posedge clk);
        rst <= 1'b0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            cycle = cycle + 1;
            // response side
            if (rsp_valid && rsp_ready) begin
                $fwrite(fd, "%08x\n", rsp_rdata);
                nresp = nresp + 1;
                last = cycle;
            end
            rsp_ready <= ($unsigned($random(seed)) % 100) >= bp;
            // request side
            if (req_valid && req_ready) begin
                if (first < 0) first = cycle;
                idx = idx + 1;
                gap = (idx < n) ? stim[idx][71:64] : 0;
                req_valid <= 1'b0;
            end
            if ((!req_valid || req_ready) && init_done && idx < n) begin
                if (gap > 0) begin
                    gap = gap - 1;
                    req_valid <= 1'b0;
                end else begin
                    req_valid <= 1'b1;
                    req_write <= stim[idx][60];
                    req_mask  <= stim[idx][59:56];
                    req_addr  <= stim[idx][32 +: ADDR_W];
                    req_wdata <= stim[idx][31:0];
                end
            end
            if (idx >= n && nresp >= nreads) begin
                tail = tail + 1;
                if (tail == 64) begin
                    $fwrite(fd, "span %0d\nerrors %0d\nrefreshes %0d\ncycles %0d\n",
                            last - first, errors, refreshes, cycle);
                    $fclose(fd);
                    $finish;
                end
            end
            if (cycle > 200_000 + 400 * n) begin
                $fwrite(fd, "timeout\n");
                $fclose(fd);
                $finish;
            end
        end
    end
endmodule
`default_nettype wire
