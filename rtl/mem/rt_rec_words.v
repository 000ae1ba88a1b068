`default_nettype none
// rt_rec_words: the sequential rt_core's word port onto a record port (docs/architecture.md
// "Scene memory"), so that rt_core runs on a record memory such as rt_rec_cache.
//
// Word side (rt_core's node or triangle memory port): word_req_valid_i / word_req_ready_o /
// word_req_addr_i (word address in the packed layout: HDR_WORDS header words, then record i at
// words HDR_WORDS + i*REC_WORDS ..), word_resp_valid_o / word_resp_data_o: one response per
// request, in order, two cycles or more after it, never held back (rt_core takes every word
// the cycle it arrives). A header word comes from hdr_i. The request is registered first
// (rt_core's address is a product; the record/word split is another), then decided: the
// adapter keeps the last record it fetched, a word of that record is answered the next cycle
// (one word per cycle), a word of another record fetches it (one record request outstanding;
// a further word waits in the request register). word_req_ready_o depends on registers only.
// rt_core reads a record's words in a run, so a node record costs one record request.
//
// Record side: req_valid_o / req_ready_i / req_index_o / req_tag_o (always 0),
// resp_valid_i / resp_ready_o (always 1) / resp_data_i / resp_tag_i (ignored: one request
// outstanding). inval_i (any scene write) forgets the kept record; rst (the core's reset,
// ABORT included) forgets it and any fetch (the record memory drops the response at ABORT).
module rt_rec_words #(
    parameter integer REC_WORDS = 14,   // 32-bit words per record
    parameter integer HDR_WORDS = 0,    // header words before record 0 (<= 4)
    parameter integer AW        = 21,   // word-address bits
    parameter integer IDX_W     = 17,   // record index bits
    parameter integer TAG_W     = 1
) (
    input  wire                     clk,
    input  wire                     rst,
    input  wire                     inval_i,
    // word port (rt_core)
    input  wire                     word_req_valid_i,
    output wire                     word_req_ready_o,
    input  wire [AW-1:0]            word_req_addr_i,
    output wire                     word_resp_valid_o,
    output wire [31:0]              word_resp_data_o,
    input  wire [HDR_WORDS*32+31:0] hdr_i,
    // record port
    output wire                     req_valid_o,
    input  wire                     req_ready_i,
    output wire [IDX_W-1:0]         req_index_o,
    output wire [TAG_W-1:0]         req_tag_o,
    input  wire                     resp_valid_i,
    output wire                     resp_ready_o,
    input  wire [REC_WORDS*32-1:0]  resp_data_i,
    input  wire [TAG_W-1:0]         resp_tag_i
);
    localparam integer REC_W = REC_WORDS * 32;
    localparam [63:0]  HDR64 = {32'd0, HDR_WORDS};

    generate
        if (REC_WORDS < 1 || REC_WORDS > 32 || HDR_WORDS < 0 || HDR_WORDS > 4 ||
            IDX_W > AW || TAG_W < 1) begin : g_bad
            rtunit_param_error_rt_rec_words_params u_err ();
        end
    endgenerate

    reg           a_v_q;                                     // registered word request
    reg [AW-1:0]  a_addr_q;
    wire [AW-1:0] rel = a_addr_q - HDR64[AW-1:0];
    wire [AW-1:0] rec;
    wire [4:0]    k;
    rt_rec_div #(.D(REC_WORDS), .AW(AW)) u_div (.addr_i(rel), .rec_o(rec), .word_o(k));
    wire          is_hdr;
    generate
        if (HDR_WORDS > 0) begin : g_hdr
            assign is_hdr = {{(64-AW){1'b0}}, a_addr_q} < HDR64;
        end else begin : g_nohdr
            assign is_hdr = 1'b0;
        end
    endgenerate

    reg              buf_v_q, pend_q, rq_v_q, resp_v_q;
    reg [IDX_W-1:0]  buf_idx_q, pend_idx_q;
    reg [REC_W-1:0]  buf_q;
    reg [4:0]        pend_k_q;
    reg [31:0]       resp_d_q;

    wire [HDR_WORDS*32+31:0] hdr_w = hdr_i >> {a_addr_q[2:0], 5'd0};
    // the registered request is decided this cycle unless a fetch is outstanding
    wire accept = a_v_q && !pend_q;
    wire in_buf = buf_v_q && buf_idx_q == rec[IDX_W-1:0];
    assign word_req_ready_o = !a_v_q || !pend_q;
    always @(posedge clk) begin
        if (rst) begin
            a_v_q <= 1'b0;
        end else if (word_req_ready_o) begin
            a_v_q    <= word_req_valid_i;
            a_addr_q <= word_req_addr_i;
        end
    end

    always @(posedge clk) begin
        if (rst) begin
            buf_v_q  <= 1'b0;
            pend_q   <= 1'b0;
            rq_v_q   <= 1'b0;
            resp_v_q <= 1'b0;
        end else begin
            resp_v_q <= 1'b0;
            if (inval_i) buf_v_q <= 1'b0;
            if (accept) begin
                if (is_hdr) begin
                    resp_v_q <= 1'b1;
                    resp_d_q <= hdr_w[31:0];
                end else if (in_buf && !inval_i) begin
                    resp_v_q <= 1'b1;
                    resp_d_q <= buf_q[32*k +: 32];
                end else begin
                    pend_q     <= 1'b1;
                    rq_v_q     <= 1'b1;
                    pend_idx_q <= rec[IDX_W-1:0];
                    pend_k_q   <= k;
                    buf_v_q    <= 1'b0;
                end
            end
            if (req_valid_o && req_ready_i) rq_v_q <= 1'b0;
            if (pend_q && !rq_v_q && resp_valid_i) begin
                pend_q    <= 1'b0;
                buf_v_q   <= !inval_i;
                buf_idx_q <= pend_idx_q;
                buf_q     <= resp_data_i;
                resp_v_q  <= 1'b1;
                resp_d_q  <= resp_data_i[32*pend_k_q +: 32];
            end
        end
    end

    assign req_valid_o       = rq_v_q;
    assign req_index_o       = pend_idx_q;
    assign req_tag_o         = {TAG_W{1'b0}};
    assign resp_ready_o      = 1'b1;
    assign word_resp_valid_o = resp_v_q;
    assign word_resp_data_o  = resp_d_q;

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, resp_tag_i, rec, hdr_w};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
