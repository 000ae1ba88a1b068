// Testbench for rt_rec_bram (tests/rtl/test_core_mt.py).
//
// 1. Upload: +wr lines are {addr[31:0], data[31:0]} (64-bit hex, in any order), written
//    through the word-address port, one per cycle with random idle cycles.
// 2. Read-back (MEMCRC): every word address 0..+nw-1 with rd_waddr_i high; each line
//    "m DATA" of +out is the word rdata_o gives one cycle after its address.
// 3. Records: +rq lines are record indices, requested in order with tag = the request's
//    number (random idle cycles, +idle percent) while the sink applies random backpressure
//    (+bp percent); each response is a line "r TAG DATA" (DATA the whole record, hex), and
//    the stream protocol is checked (a stalled response stays valid and unchanged).
//    With WORD_PORT = 1 the word read port runs beside them: +wq lines are word addresses,
//    requested in order (random idle cycles) one at a time as the port takes them; each
//    response is a line "w ADDR DATA CYCLE" (the address of the oldest request not yet
//    answered; the phase-3 cycle),
//    and a response without a request outstanding is an error.
//    Then "h HDR" (hdr_o) and "cycles C" of phase 3 until the last record response.
`timescale 1ns/1ps
module tb_rec_bram;
    parameter integer REC_WORDS = 14;
    parameter integer HDR_WORDS = 0;
    parameter integer CAP = 100;
    parameter integer AW = 11;
    parameter integer WORD_PORT = 0;
    localparam integer TW = 16;
    localparam integer RW = REC_WORDS * 32;
    localparam integer HW = (HDR_WORDS > 0) ? HDR_WORDS : 1;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [63:0] wr [0:(1<<16)-1];
    reg [31:0] rq [0:(1<<16)-1];
    reg [31:0] wq [0:(1<<16)-1];
    integer n_wr, n_words, n_rq, n_wq, seed, idle_pct, bp_pct, fout, i, sent, got;
    integer wsent, wgot;
    reg fire, wfire, rec_live;
    reg [8*256-1:0] wr_file, rq_file, out_file, wq_file;
    longint cycles;

    reg           we, rdw;
    reg [AW-1:0]  waddr;
    reg [31:0]    wdata;
    wire [31:0]   rdata;
    reg           req_valid;
    wire          req_ready;
    reg [31:0]    req_index;
    reg [TW-1:0]  req_tag;
    wire          resp_valid;
    reg           resp_ready;
    wire [RW-1:0] resp_data;
    wire [TW-1:0] resp_tag;
    wire [HW*32-1:0] hdr;
    reg           held_q;
    reg [RW+TW-1:0] held;
    reg           wrd_valid;
    reg [AW-1:0]  wrd_addr;
    wire          wrd_ready, wrd_rvalid;
    wire [31:0]   wrd_data;

    rt_rec_bram #(.REC_WORDS(REC_WORDS), .HDR_WORDS(HDR_WORDS), .CAP(CAP), .AW(AW),
                  .IDX_W(24), .TAG_W(TW), .WORD_PORT(WORD_PORT)) dut (
        .clk(clk), .rst(rst), .rd_waddr_i(rdw), .we_i(we), .waddr_i(waddr), .wdata_i(wdata),
        .rdata_o(rdata), .req_valid_i(req_valid), .req_ready_o(req_ready),
        .req_index_i(req_index[23:0]), .req_tag_i(req_tag), .resp_valid_o(resp_valid),
        .resp_ready_i(resp_ready), .resp_data_o(resp_data), .resp_tag_o(resp_tag),
        .wrd_valid_i(wrd_valid), .wrd_ready_o(wrd_ready), .wrd_addr_i(wrd_addr),
        .wrd_valid_o(wrd_rvalid), .wrd_data_o(wrd_data), .hdr_o(hdr));

    initial begin
        if (!$value$plusargs("wr=%s", wr_file)) $fatal(1, "need +wr");
        if (!$value$plusargs("rq=%s", rq_file)) $fatal(1, "need +rq");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("nwr=%d", n_wr)) $fatal(1, "need +nwr");
        if (!$value$plusargs("nw=%d", n_words)) $fatal(1, "need +nw");
        if (!$value$plusargs("nrq=%d", n_rq)) $fatal(1, "need +nrq");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (!$value$plusargs("nwq=%d", n_wq)) n_wq = 0;
        if (n_wq > 0) begin
            if (!$value$plusargs("wq=%s", wq_file)) $fatal(1, "need +wq");
            $readmemh(wq_file, wq, 0, n_wq - 1);
        end
        $readmemh(wr_file, wr, 0, n_wr - 1);
        $readmemh(rq_file, rq, 0, n_rq - 1);
        fout = $fopen(out_file, "w");
        void'($urandom(seed));
        we = 0; rdw = 0; waddr = 0; wdata = 0; req_valid = 0; resp_ready = 0; req_index = 0;
        req_tag = 0; held_q = 0; wrd_valid = 0; wrd_addr = 0;
        repeat (3) @(posedge clk);
        rst = 0;
        // 1. upload
        i = 0;
        while (i < n_wr) begin
            @(negedge clk);
            if (($urandom % 100) >= idle_pct) begin
                we = 1; waddr = wr[i][32 +: AW]; wdata = wr[i][31:0]; i = i + 1;
            end else begin
                we = 0;
            end
        end
        @(negedge clk);
        we = 0;
        // 2. read-back: address in cycle t, word in cycle t+1
        rdw = 1;
        for (i = 0; i < n_words; i = i + 1) begin
            waddr = i[AW-1:0];
            @(posedge clk);
            #1;
            $fwrite(fout, "m %08x\n", rdata);
        end
        @(negedge clk);
        rdw = 0;
        // 3. records
        sent = 0; got = 0; cycles = 0; fire = 0; wsent = 0; wgot = 0; wfire = 0;
        while (got < n_rq || wgot < n_wq) begin
            @(negedge clk);
            rec_live = got < n_rq;
            if (fire) sent = sent + 1;
            if (wfire) wsent = wsent + 1;
            if (!wrd_valid || wfire) begin
                if (wsent < n_wq && ($urandom % 100) >= idle_pct) begin
                    wrd_valid = 1; wrd_addr = wq[wsent][AW-1:0];
                end else begin
                    wrd_valid = 0;
                end
            end
            if (!req_valid || fire) begin
                if (sent < n_rq && ($urandom % 100) >= idle_pct) begin
                    req_valid = 1; req_index = rq[sent]; req_tag = sent[TW-1:0];
                end else begin
                    req_valid = 0;
                end
            end
            resp_ready = ($urandom % 100) >= bp_pct;
            #1;
            fire = req_valid && req_ready;
            wfire = wrd_valid && wrd_ready;
            if (wrd_rvalid) begin
                if (wgot >= wsent) $fatal(1, "word response without a request");
                $fwrite(fout, "w %0x %08x %0d\n", wq[wgot][AW-1:0], wrd_data, cycles);
                wgot = wgot + 1;
            end
            if (held_q && (!resp_valid || {resp_tag, resp_data} != held))
                $fatal(1, "response changed while stalled");
            held_q = resp_valid && !resp_ready;
            held = {resp_tag, resp_data};
            if (resp_valid && resp_ready) begin
                $fwrite(fout, "r %0x %0x\n", resp_tag, resp_data);
                got = got + 1;
            end
            @(posedge clk);
            if (rec_live) cycles = cycles + 1;
        end
        $fwrite(fout, "h %0x\ncycles %0d\n", hdr, cycles);
        $fclose(fout);
        $finish;
    end
endmodule
