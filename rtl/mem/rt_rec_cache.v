`default_nettype none
// rt_rec_cache: one scene memory (node or triangle records) in SDRAM behind a record cache in
// block RAM, with the record port of docs/architecture.md "Scene memory" on the core side.
//
// Record port (the interface shared with rt_rec_bram and the many-rays core):
//   core -> memory: req_valid_i, req_ready_o, req_index_i (record index), req_tag_i
//   memory -> core: resp_valid_o, resp_ready_i, resp_data_o (the whole record, word k at bits
//                   32k+31..32k), resp_tag_o (the request's tag)
// Responses come back in any order (hits overtake misses); the tag says whose. A request is
// accepted only when its response has a slot in the RESP_DEPTH-entry output FIFO, so
// resp_ready_i may stay low as long as it likes. Latency: 3 cycles on a hit, an SDRAM line fill
// (REC_WORDS word reads) on a miss. Up to MISSES misses are outstanding; hits are answered
// meanwhile. hdr_o holds the HDR_WORDS scene-header words that precede record 0 (q16 node
// memories: QHEADER_WORDS; stable while rays run).
//
// Organisation: the first PIN records are pinned in their own block RAM, written as the scene is
// uploaded and never evicted (the BVH packer numbers nodes breadth-first from the root, so
// these are the top levels of the tree; triangles are pinned in leaf order). The other records
// go through a direct-mapped cache of LINES one-record lines (record r in line r mod LINES;
// tag RAM {valid, r / LINES}). A miss takes an entry of the miss queue, which issues the line's
// word reads to the SDRAM port in order and, because the SDRAM port answers reads in order,
// completes in order: the completed line is written into the cache and answered from the
// assembled register (two misses of one line both get their own record).
//
// Upload (we_i, waddr_i, wdata_i; one word per cycle at most, word address in the packed
// layout: record i at words HDR_WORDS + i*REC_WORDS ..): each word goes to SDRAM at the padded
// address BASE + i*STRIDE + k (STRIDE = REC_WORDS rounded up to a power of two, so a record
// never crosses an SDRAM row and a line fill is one run of row hits), through a WBUF-entry write
// FIFO (wr_overflow_o flags a lost word: the upload came faster than the SDRAM takes it);
// pinned words also go into the pin RAM, header words into hdr_o, and the line record i maps to
// is invalidated. rst (not the core's soft reset) clears every line first (LINES cycles,
// req_ready_o low meanwhile). flush_i (ABORT) drops every owed response: the output FIFO is
// emptied and outstanding line fills complete without answering.
//
// SDRAM port (to sdram_ctrl or an arbiter in front of it): sd_req_* (valid/ready; write or
// 32-bit word read at a word address), sd_rsp_* (read data in request order, valid/ready).
// hit_o / miss_o pulse once per request (pinned records count as hits); busy_o is high while
// words wait to be written or line fills are outstanding.
module rt_rec_cache #(
    parameter integer REC_WORDS  = 14,   // 32-bit words per record (NODE_WORDS, TRI_WORDS ...)
    parameter integer HDR_WORDS  = 0,    // header words before record 0 (<= 4)
    parameter integer AW         = 21,   // upload word-address bits
    parameter integer IDX_W      = 17,   // record index bits
    parameter integer TAG_W      = 4,
    parameter integer LINES      = 256,  // cache lines (records), a power of two >= 2
    parameter integer PIN        = 64,   // pinned records (0: none)
    parameter integer MISSES     = 4,    // outstanding line fills, a power of two >= 2
    parameter integer RESP_DEPTH = 8,    // output FIFO entries, a power of two >= 2
    parameter integer WBUF       = 16,   // upload write FIFO entries, a power of two >= 2
    parameter integer SD_AW      = 23,   // SDRAM word-address bits
    parameter integer BASE       = 0,    // SDRAM word address of the header / record 0
                                         // (STRIDE-aligned)
    parameter integer PF_DEPTH   = 16,   // MEMCRC prefetch FIFO entries (power of two)
    parameter integer PF_AHEAD   = 8     // words prefetched before mrd_ready_o
) (
    input  wire                       clk,
    input  wire                       rst,
    input  wire                       flush_i,
    // upload (packed layout)
    input  wire                       we_i,
    input  wire [AW-1:0]              waddr_i,
    input  wire [31:0]                wdata_i,
    output wire                       wr_overflow_o,
    // MEMCRC read-back: words of the packed layout from maddr_i on, prefetched from SDRAM
    input  wire                       mrd_i,       // read-back of this memory (core idle)
    input  wire [AW-1:0]              maddr_i,     // word address; steps by one
    output wire                       mrd_ready_o, // the word at maddr_i and PF_AHEAD more
    output wire [31:0]                mrd_data_o,  // word at maddr_i (once mrd_ready_o rose)
    // record port
    input  wire                       req_valid_i,
    output wire                       req_ready_o,
    input  wire [IDX_W-1:0]           req_index_i,
    input  wire [TAG_W-1:0]           req_tag_i,
    output wire                       resp_valid_o,
    input  wire                       resp_ready_i,
    output wire [REC_WORDS*32-1:0]    resp_data_o,
    output wire [TAG_W-1:0]           resp_tag_o,
    output wire [HDR_WORDS*32+31:0]   hdr_o,       // header words, then 32 zero bits
    // SDRAM port
    output wire                       sd_req_valid_o,
    input  wire                       sd_req_ready_i,
    output wire [SD_AW-1:0]           sd_req_addr_o,
    output wire                       sd_req_write_o,
    output wire [31:0]                sd_req_wdata_o,
    input  wire                       sd_rsp_valid_i,
    output wire                       sd_rsp_ready_o,
    input  wire [31:0]                sd_rsp_data_i,
    // status
    output wire                       hit_o,
    output wire                       miss_o,
    output wire                       busy_o
);
    localparam integer REC_W  = REC_WORDS * 32;
    localparam integer LB     = $clog2(LINES);
    localparam integer SW     = $clog2(REC_WORDS);          // log2 STRIDE
    localparam integer STRIDE = 1 << SW;
    localparam integer TGW    = IDX_W - LB;                  // stored tag bits
    localparam integer MB     = $clog2(MISSES);
    localparam integer RB     = $clog2(RESP_DEPTH);
    localparam integer PB     = (PIN > 1) ? $clog2(PIN) : 1;
    localparam integer KB     = (REC_WORDS > 1) ? $clog2(REC_WORDS) : 1;
    localparam [63:0]  BASE64 = {32'd0, BASE};
    localparam [63:0]  RBASE64 = BASE64 + ((HDR_WORDS > 0) ? {32'd0, STRIDE} : 64'd0);  // record 0
    localparam [LB-1:0] LAST_LINE = LINES[LB-1:0] - 1'b1;
    localparam [KB-1:0] LAST_WORD = REC_WORDS[KB-1:0] - 1'b1;
    localparam [RB:0]   RESP_N = RESP_DEPTH[RB:0];
    localparam [MB+1:0] MISS_N = MISSES[MB+1:0];
    localparam [63:0]   PIN64 = {32'd0, PIN};

    generate
        if (LINES < 2 || (1 << LB) != LINES || LB >= IDX_W) begin : g_bad_lines
            rtunit_param_error_rt_rec_cache_lines u_err ();
        end
        if (MISSES < 2 || (1 << MB) != MISSES || RESP_DEPTH < 2 || (1 << RB) != RESP_DEPTH)
        begin : g_bad_q
            rtunit_param_error_rt_rec_cache_queue_depths u_err ();
        end
        if (REC_WORDS < 1 || REC_WORDS > 32 || HDR_WORDS < 0 || HDR_WORDS > 4 || PIN < 0 ||
            BASE % STRIDE != 0 || IDX_W + SW > SD_AW) begin : g_bad_p
            rtunit_param_error_rt_rec_cache_params u_err ();
        end
    endgenerate

    // ---------------------------------------------------------------- upload
    wire pf_route, pf_issue, pf_in_ready;                    // MEMCRC prefetch (below)
    // stage: record index and word of the written address (one cycle), then the write FIFO
    // the same stage maps the MEMCRC prefetch address (no upload meanwhile)
    reg  [AW-1:0] pf_a_q;
    wire [AW-1:0] w_in  = we_i ? waddr_i : pf_a_q;
    wire          w_in_hdr;                                  // w_in is a header word
    wire [AW-1:0] w_rel = w_in - HDR_WORDS[AW-1:0];
    wire [AW-1:0] w_rec;
    wire [4:0]    w_word;
    rt_rec_div #(.D(REC_WORDS), .AW(AW)) u_wdiv (
        .addr_i(w_rel), .rec_o(w_rec), .word_o(w_word)
    );
    reg              wv_q, whdr_q;
    reg [AW-1:0]     wrec_q, wraw_q;
    reg [KB-1:0]     wword_q;
    reg [31:0]       wdata_q;
    always @(posedge clk) begin
        if (rst) wv_q <= 1'b0;
        else     wv_q <= we_i;
        wrec_q  <= w_rec;
        wword_q <= w_word[KB-1:0];
        wdata_q <= wdata_i;
        wraw_q  <= w_in;
    end
    always @(posedge clk) whdr_q <= w_in_hdr;
    wire wrec_ok = (wrec_q >> IDX_W) == 0;                   // inside the index range
    wire wv_rec  = wv_q && !whdr_q && wrec_ok;
    wire wv_sd   = wv_q && (whdr_q || wrec_ok);             // header words go to SDRAM too

    // header words
    genvar gh;
    generate
        for (gh = 0; gh < HDR_WORDS; gh = gh + 1) begin : g_hdr
            reg [31:0] hdr_q;
            always @(posedge clk) begin
                if (wv_q && whdr_q && {{(32-AW){1'b0}}, wraw_q} == gh) hdr_q <= wdata_q;
            end
            assign hdr_o[32*gh +: 32] = hdr_q;
        end
        if (HDR_WORDS > 0) begin : g_is_hdr
            assign w_in_hdr = {{(32-AW){1'b0}}, w_in} < HDR_WORDS;
        end else begin : g_no_hdr
            assign w_in_hdr = 1'b0;
        end
    endgenerate
    assign hdr_o[HDR_WORDS*32 +: 32] = 32'd0;

    // write FIFO to SDRAM
    wire [63:0]      wsd64 = whdr_q ? BASE64 + {{(64-AW){1'b0}}, wraw_q} :
                             RBASE64 + ({{(64-AW){1'b0}}, wrec_q} << SW) + {{(64-KB){1'b0}}, wword_q};
    wire [SD_AW-1:0] wsd_addr = wsd64[SD_AW-1:0];
    wire             wf_in_ready, wf_valid, wf_ready;
    wire [SD_AW+31:0] wf_data;
    localparam integer WFB = $clog2(WBUF);
    wire [WFB:0]     wf_count;
    sync_fifo #(.WIDTH(SD_AW + 32), .DEPTH(WBUF)) u_wfifo (
        .clk(clk), .rst(rst),
        .in_valid_i(wv_sd), .in_ready_o(wf_in_ready), .in_data_i({wsd_addr, wdata_q}),
        .out_valid_o(wf_valid), .out_ready_i(wf_ready), .out_data_o(wf_data),
        .count_o(wf_count)
    );
    reg wovf_q;
    always @(posedge clk) begin
        if (rst)                       wovf_q <= 1'b0;
        else if (wv_sd && !wf_in_ready) wovf_q <= 1'b1;
    end
    assign wr_overflow_o = wovf_q;

    // ---------------------------------------------------------------- rams
    reg [REC_W-1:0] line_mem [0:LINES-1];
    reg [TGW:0]     tag_mem  [0:LINES-1];                    // {valid, index / LINES}

    // clear sweep after reset
    reg          sweep_q;
    reg [LB-1:0] sweep_ptr_q;
    always @(posedge clk) begin
        if (rst) begin
            sweep_q     <= 1'b1;
            sweep_ptr_q <= {LB{1'b0}};
        end else if (sweep_q) begin
            sweep_ptr_q <= sweep_ptr_q + 1'b1;
            if (sweep_ptr_q == LAST_LINE) sweep_q <= 1'b0;
        end
    end

    // ---------------------------------------------------------------- request stage
    reg [RB:0]    owed_q;                                    // responses accepted, not taken
    reg [MB:0]    m_alloc_q, m_issue_q, m_done_q;            // miss queue pointers
    wire [MB:0]   m_used = m_alloc_q - m_done_q;
    reg           s1_v_q;
    reg [IDX_W-1:0] s1_idx_q;
    reg [TAG_W-1:0] s1_tag_q;
    reg [REC_W-1:0] s1_line_q;
    reg [TGW:0]     s1_tagm_q;

    // room for one more miss besides the request in stage 1 (which may be one)
    wire m_room  = ({1'b0, m_used} + {{(MB+1){1'b0}}, s1_v_q}) < MISS_N;
    wire o_room  = owed_q < RESP_N;
    assign req_ready_o = !sweep_q && m_room && o_room && !flush_i && !pf_route;
    wire accept  = req_valid_i && req_ready_o;

    wire [LB-1:0] req_line = req_index_i[LB-1:0];
    always @(posedge clk) begin
        s1_line_q <= line_mem[req_line];
        s1_tagm_q <= tag_mem[req_line];
        s1_idx_q  <= req_index_i;
        s1_tag_q  <= req_tag_i;
    end
    always @(posedge clk) begin
        if (rst || flush_i) s1_v_q <= 1'b0;
        else                s1_v_q <= accept;
    end

    // pinned records: one 32-bit bank per word of the record
    wire             s1_pin;
    wire [REC_W-1:0] s1_pin_data;
    genvar gk;
    generate
        if (PIN > 0) begin : g_pin
            assign s1_pin = {{(64-IDX_W){1'b0}}, s1_idx_q} < PIN64;
            for (gk = 0; gk < REC_WORDS; gk = gk + 1) begin : g_bank
                reg [31:0] bank [0:PIN-1];
                reg [31:0] rd_q;
                always @(posedge clk) begin
                    if (wv_rec && {{(32-KB){1'b0}}, wword_q} == gk && {{(64-AW){1'b0}}, wrec_q} < PIN64)
                        bank[wrec_q[PB-1:0]] <= wdata_q;
                end
                always @(posedge clk) begin
                    rd_q <= bank[req_index_i[PB-1:0]];
                end
                assign s1_pin_data[32*gk +: 32] = rd_q;
            end
        end else begin : g_nopin
            assign s1_pin      = 1'b0;
            assign s1_pin_data = {REC_W{1'b0}};
        end
    endgenerate

    wire s1_tag_hit = s1_tagm_q[TGW] && s1_tagm_q[TGW-1:0] == s1_idx_q[IDX_W-1:LB];
    wire s1_hit     = s1_v_q && (s1_pin || s1_tag_hit);
    wire s1_miss    = s1_v_q && !(s1_pin || s1_tag_hit);
    assign hit_o  = s1_hit;
    assign miss_o = s1_miss;

    // ---------------------------------------------------------------- miss queue
    reg [IDX_W-1:0] mq_idx  [0:MISSES-1];
    reg [TAG_W-1:0] mq_tag  [0:MISSES-1];
    reg             mq_drop [0:MISSES-1];
    reg             mq_stale[0:MISSES-1];                    // an upload write came meanwhile
    integer m;
    always @(posedge clk) begin
        if (s1_miss) begin
            mq_idx[m_alloc_q[MB-1:0]] <= s1_idx_q;
            mq_tag[m_alloc_q[MB-1:0]] <= s1_tag_q;
        end
        for (m = 0; m < MISSES; m = m + 1) begin
            if (s1_miss && m_alloc_q[MB-1:0] == m[MB-1:0])
                mq_drop[m] <= flush_i;
            else if (flush_i)
                mq_drop[m] <= 1'b1;
            if (s1_miss && m_alloc_q[MB-1:0] == m[MB-1:0])
                mq_stale[m] <= wv_rec;
            else if (wv_rec)
                mq_stale[m] <= 1'b1;
        end
    end

    // issue: the word reads of the line at m_issue_q (writes first)
    reg [KB-1:0] iw_q;
    wire         rd_pend   = m_issue_q != m_alloc_q;
    wire [IDX_W-1:0] i_idx = mq_idx[m_issue_q[MB-1:0]];
    wire [63:0]      rd64 = RBASE64 + ({{(64-IDX_W){1'b0}}, i_idx} << SW) +
                            {{(64-KB){1'b0}}, iw_q};
    wire [SD_AW-1:0] rd_addr = rd64[SD_AW-1:0];
    assign sd_req_valid_o = wf_valid || rd_pend || pf_issue;
    assign sd_req_write_o = wf_valid;
    assign sd_req_addr_o  = wf_valid ? wf_data[32 +: SD_AW] : rd_pend ? rd_addr : wsd_addr;
    assign sd_req_wdata_o = wf_data[31:0];
    assign wf_ready       = sd_req_ready_i;
    wire   rd_fire        = !wf_valid && rd_pend && sd_req_ready_i;
    wire   pf_fire        = !wf_valid && !rd_pend && pf_issue && sd_req_ready_i;
    wire   rd_last        = iw_q == LAST_WORD;

    // fill: words of the line at m_done_q, in order
    reg [KB-1:0]    fw_q;
    reg [REC_W-1:0] fill_q;
    reg             line_v_q;                                // fill_q complete, not yet answered
    wire            f_drop = mq_drop[m_done_q[MB-1:0]];
    wire            f_keep = !mq_stale[m_done_q[MB-1:0]];   // write the line into the cache
    wire [IDX_W-1:0] f_idx = mq_idx[m_done_q[MB-1:0]];
    wire [TAG_W-1:0] f_tag = mq_tag[m_done_q[MB-1:0]];
    assign sd_rsp_ready_o = pf_route ? pf_in_ready : !line_v_q;
    wire   f_word = sd_rsp_valid_i && !line_v_q && !pf_route;
    wire   f_push = line_v_q && !s1_hit;                     // output FIFO: hits first
    wire   f_resp = f_push && !f_drop;

    always @(posedge clk) begin
        if (f_word) fill_q[32*fw_q +: 32] <= sd_rsp_data_i;
    end

    // line and tag RAM writes: the reset sweep, upload invalidation, then fills
    wire [LB-1:0] inv_line = wrec_q[LB-1:0];
    always @(posedge clk) begin
        if (sweep_q)
            tag_mem[sweep_ptr_q] <= {(TGW+1){1'b0}};
        else if (wv_rec)
            tag_mem[inv_line] <= {(TGW+1){1'b0}};
        else if (f_push && f_keep)
            tag_mem[f_idx[LB-1:0]] <= {1'b1, f_idx[IDX_W-1:LB]};
    end
    always @(posedge clk) begin
        if (f_push && f_keep && !sweep_q && !wv_rec)
            line_mem[f_idx[LB-1:0]] <= fill_q;
    end

    always @(posedge clk) begin
        if (rst) begin
            m_alloc_q <= {(MB+1){1'b0}};
            m_issue_q <= {(MB+1){1'b0}};
            m_done_q  <= {(MB+1){1'b0}};
            iw_q      <= {KB{1'b0}};
            fw_q      <= {KB{1'b0}};
            line_v_q  <= 1'b0;
        end else begin
            if (s1_miss) m_alloc_q <= m_alloc_q + 1'b1;
            if (rd_fire) begin
                iw_q <= rd_last ? {KB{1'b0}} : iw_q + 1'b1;
                if (rd_last) m_issue_q <= m_issue_q + 1'b1;
            end
            if (f_word) begin
                fw_q <= (fw_q == LAST_WORD) ? {KB{1'b0}} : fw_q + 1'b1;
                if (fw_q == LAST_WORD) line_v_q <= 1'b1;
            end
            if (f_push) begin
                line_v_q <= 1'b0;
                m_done_q <= m_done_q + 1'b1;
            end
        end
    end


    // ---------------------------------------------------------------- MEMCRC prefetch
    // Starts once no line fill is outstanding; reads run ahead of maddr_i into a FIFO whose
    // head is the word at maddr_i; a step of maddr_i pops it. Responses to prefetch reads are
    // routed here (pf_route) until the last one is back after mrd_i falls.
    localparam integer PFB = $clog2(PF_DEPTH);
    localparam [PFB:0] PF_N = PF_DEPTH[PFB:0];
    localparam [PFB:0] PF_GO = PF_AHEAD[PFB:0];
    reg           pf_on_q;                                   // prefetch running
    reg [PFB:0]   pf_out_q;                                  // reads issued, not yet back
    reg [AW-1:0]  pf_prev_q;
    wire          pf_valid;
    wire [PFB:0]  pf_count;
    assign        pf_route = pf_on_q || pf_out_q != 0;
    wire          pf_pop   = pf_on_q && mrd_i && maddr_i != pf_prev_q;
    // stage holds pf_a_q's address (no upload), and the FIFO has room for every read
    assign        pf_issue = pf_on_q && mrd_i && !wv_q && wraw_q == pf_a_q &&
                             ({1'b0, pf_out_q} + {1'b0, pf_count}) < {1'b0, PF_N};
    wire          pf_push  = pf_route && sd_rsp_valid_i && pf_in_ready;
    always @(posedge clk) begin
        if (rst) begin
            pf_on_q  <= 1'b0;
            pf_out_q <= {(PFB+1){1'b0}};
        end else begin
            if (!mrd_i)
                pf_on_q <= 1'b0;
            else if (!pf_on_q && m_used == 0 && !s1_v_q && pf_out_q == 0)
                pf_on_q <= 1'b1;
            pf_out_q <= pf_out_q + {{PFB{1'b0}}, pf_fire} - {{PFB{1'b0}}, pf_push};
        end
        if (!pf_on_q) begin
            pf_a_q    <= maddr_i;
            pf_prev_q <= maddr_i;
        end else begin
            if (pf_fire) pf_a_q <= pf_a_q + 1'b1;
            pf_prev_q <= maddr_i;
        end
    end
    sync_fifo #(.WIDTH(32), .DEPTH(PF_DEPTH)) u_pf (
        .clk(clk), .rst(rst || !pf_on_q),
        .in_valid_i(pf_push && pf_on_q), .in_ready_o(pf_in_ready), .in_data_i(sd_rsp_data_i),
        .out_valid_o(pf_valid), .out_ready_i(pf_pop), .out_data_o(mrd_data_o),
        .count_o(pf_count)
    );
    assign mrd_ready_o = pf_on_q && pf_count >= PF_GO;

    // ---------------------------------------------------------------- output
    wire             o_push = s1_hit || f_resp;
    wire [REC_W-1:0] o_data = s1_hit ? (s1_pin ? s1_pin_data : s1_line_q) : fill_q;
    wire [TAG_W-1:0] o_tag  = s1_hit ? s1_tag_q : f_tag;
    wire             o_in_ready, o_valid;
    wire [RB:0]      o_count;
    assign resp_valid_o = o_valid && !flush_i;               // nothing leaves at a flush
    sync_fifo #(.WIDTH(REC_W + TAG_W), .DEPTH(RESP_DEPTH)) u_out (
        .clk(clk), .rst(rst || flush_i),
        .in_valid_i(o_push), .in_ready_o(o_in_ready), .in_data_i({o_tag, o_data}),
        .out_valid_o(o_valid), .out_ready_i(resp_ready_i && !flush_i),
        .out_data_o({resp_tag_o, resp_data_o}), .count_o(o_count)
    );
    wire o_take = resp_valid_o && resp_ready_i;
    always @(posedge clk) begin
        if (rst || flush_i) owed_q <= {(RB+1){1'b0}};
        else                owed_q <= owed_q + {{RB{1'b0}}, accept} - {{RB{1'b0}}, o_take};
    end

    assign busy_o = wv_q || wf_valid || (m_used != 0) || sweep_q || pf_route;

    // o_in_ready is never low on a push: owed_q reserves a slot for every accepted request
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, o_in_ready, o_count, wf_count, w_word, pf_valid, wsd64, rd64};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
