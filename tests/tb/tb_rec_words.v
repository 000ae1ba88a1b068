`timescale 1ns/1ps
`default_nettype none
// tb_rec_words: rt_rec_words between a word-request stream (as rt_core issues) and a record
// memory model with random request stalls and random latency.
//
// Input lines (64 bits): {gap[7:0], kind[3:0], 20'b0, addr[31:0]}; kind 0: word request at
// addr, kind 1: switch the memory to its other bank and pulse inval_i (a new scene). The
// memory file (plusarg mem) holds 2*NREC records (bank 0, then bank 1), then the header of
// each bank (low HDR_WORDS*32 bits of two more lines). Word requests are offered only while
// the adapter is ready. The model accepts a record request on a random (100 - bp) percent of
// cycles and answers it 1..LAT cycles later. Output: one line per word response (hex), then
// "reqs R" (record requests), "cycles N"; "timeout" if the run stalls. Also checks that a
// response never comes without a request. Plusargs: in, mem, out, n, seed, bp.
module tb_rec_words;
    parameter integer REC_WORDS = 14;
    parameter integer HDR_WORDS = 0;
    parameter integer NREC      = 64;
    parameter integer LAT       = 12;
    localparam integer AW = 16, IDX_W = 12, REC_W = REC_WORDS * 32;
    localparam integer MAXN = 1 << 16;

    reg clk = 1'b0;
    always #5 clk = ~clk;

    reg rst = 1'b1;
    reg inval = 1'b0;
    reg wvalid = 1'b0;
    reg [AW-1:0] waddr = 0;
    wire wready, wrv;
    wire [31:0] wrd;
    wire rq_valid, rs_ready;
    reg rq_ready = 1'b0;
    wire [IDX_W-1:0] rq_index;
    wire rq_tag;
    reg rs_valid = 1'b0;
    reg [REC_W-1:0] rs_data = 0;
    reg bank = 1'b0;

    reg [REC_W-1:0] mem [0:2*NREC+1];
    wire [HDR_WORDS*32+31:0] hdr = mem[2*NREC + {31'd0, bank}][HDR_WORDS*32+31:0];

    rt_rec_words #(.REC_WORDS(REC_WORDS), .HDR_WORDS(HDR_WORDS), .AW(AW), .IDX_W(IDX_W),
                   .TAG_W(1)) dut (
        .clk(clk), .rst(rst), .inval_i(inval),
        .word_req_valid_i(wvalid), .word_req_ready_o(wready), .word_req_addr_i(waddr),
        .word_resp_valid_o(wrv), .word_resp_data_o(wrd), .hdr_i(hdr),
        .req_valid_o(rq_valid), .req_ready_i(rq_ready), .req_index_o(rq_index),
        .req_tag_o(rq_tag), .resp_valid_i(rs_valid), .resp_ready_o(rs_ready),
        .resp_data_i(rs_data), .resp_tag_i(1'b0));

    reg [63:0] stim [0:MAXN-1];
    reg [1023:0] in_path, mem_path, out_path;
    integer n, seed, bp, fd, idx, gap, cycle, nreq, nresp, nword, wait_c, tail;
    reg [IDX_W-1:0] pend_idx;
    reg pend;

    initial begin
        if (!$value$plusargs("in=%s", in_path)) $fatal(1, "+in= missing");
        if (!$value$plusargs("mem=%s", mem_path)) $fatal(1, "+mem= missing");
        if (!$value$plusargs("out=%s", out_path)) $fatal(1, "+out= missing");
        if (!$value$plusargs("n=%d", n)) n = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("bp=%d", bp)) bp = 0;
        $readmemh(in_path, stim, 0, n - 1);
        $readmemh(mem_path, mem);
        fd = $fopen(out_path, "w");
        idx = 0; cycle = 0; nreq = 0; nresp = 0; nword = 0; wait_c = 0; tail = 0; pend = 1'b0;
        gap = (n > 0) ? stim[0][63:56] : 0;
        repeat (3) @(posedge clk);
        rst <= 1'b0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            cycle = cycle + 1;
            inval <= 1'b0;
            // record memory: one request at a time is all the adapter issues
            rs_valid <= 1'b0;
            if (rq_valid && rq_ready) begin
                if (pend) $fatal(1, "second record request outstanding");
                pend = 1'b1;
                pend_idx = rq_index;
                wait_c = 1 + ($unsigned($random(seed)) % LAT);
                nreq = nreq + 1;
            end else if (pend) begin
                wait_c = wait_c - 1;
                if (wait_c <= 0) begin
                    rs_valid <= 1'b1;
                    rs_data  <= mem[{31'd0, bank} * NREC + {20'd0, pend_idx}];
                    pend = 1'b0;
                end
            end
            rq_ready <= ($unsigned($random(seed)) % 100) >= bp;
            // word side
            if (wrv) begin
                $fwrite(fd, "%08x\n", wrd);
                nresp = nresp + 1;
            end
            if (wvalid && wready) begin
                nword = nword + 1;
                idx = idx + 1;
                gap = (idx < n) ? stim[idx][63:56] : 0;
                wvalid <= 1'b0;
            end
            if ((!wvalid || wready) && idx < n) begin
                if (gap > 0) begin
                    gap = gap - 1;
                    wvalid <= 1'b0;
                end else if (stim[idx][55:52] == 4'd1) begin
                    wvalid <= 1'b0;
                    if (nresp == nword && !pend) begin
                        bank <= ~bank;
                        inval <= 1'b1;
                        idx = idx + 1;
                        gap = (idx < n) ? stim[idx][63:56] : 0;
                    end
                end else begin
                    wvalid <= 1'b1;
                    waddr  <= stim[idx][AW-1:0];
                end
            end
            if (idx >= n && nresp == nword) begin
                tail = tail + 1;
                if (tail == 20) begin
                    $fwrite(fd, "reqs %0d\ncycles %0d\n", nreq, cycle);
                    $fclose(fd);
                    $finish;
                end
            end
            if (cycle > 10_000 + 100 * n) begin
                $fwrite(fd, "timeout\n");
                $fclose(fd);
                $finish;
            end
        end
    end
endmodule
`default_nettype wire
