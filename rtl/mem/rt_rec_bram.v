`default_nettype none
// rt_rec_bram: a scene memory (node or triangle records) in block RAM behind the record port.
//
// REC_WORDS parallel 32-bit banks; record i is at address i of every bank (bank k holds word
// k), so a whole record is read in one cycle. The read is two registered stages: the bank
// read register (clock-enabled, the block RAM's own) and an output register (the DP16KD/EBR
// output register), so nothing but a flop drives the consumer's logic. Responses come back in
// request order, two cycles after the request without stalls, with the request's tag.
//
// Record port (docs/architecture.md "Scene memory", shared with rt_rec_cache):
//   core -> memory:  req_valid_i, req_ready_o, req_index_i (record), req_tag_i
//   memory -> core:  resp_valid_o, resp_ready_i, resp_data_o (word k at bits 32k+31..32k),
//                    resp_tag_o
// A request is accepted (req_ready_o) only when its response has room: the two stages hold
// while resp_ready_i is low, and req_ready_o depends combinationally on resp_ready_i.
//
// Upload (cmd_exec) as scene_ram: we_i writes wdata_i at word address waddr_i of the packed
// layout (HDR_WORDS header words, then record i at words HDR_WORDS + i*REC_WORDS ..). The
// word address is split into (record, word) exactly by rt_rec_div (a multiplication with a
// constant reciprocal, exact for every AW-bit address). Header words (q16 scene header) live in registers and are output on hdr_o
// (stable while rays run). Like the banks they are not cleared by rst (an ABORT resets the
// core and its memories' read pipeline, not the scene). MEMCRC read-back: with rd_waddr_i
// high the banks read the record of waddr_i, and rdata_o is the word at waddr_i one cycle
// after the address, as scene_ram's resp_data_o (requests are refused meanwhile; no request
// may be in flight). Contents must not change while rays are in flight.
//
// Word read port (WORD_PORT = 1; the frame unit's triangle-record reads, docs/frame.md):
// wrd_valid_i / wrd_ready_o take a word address of the packed layout (no header words) into
// a request register; the banks read its record in a cycle the record port leaves free (no
// request, or one that has already waited a cycle: the record port's request then waits one
// cycle), and wrd_valid_o pulses the cycle after with the word on wrd_data_o (no
// backpressure: the reader takes it). One word request at a time. With WORD_PORT = 0 the
// port is absent (its inputs unused, outputs 0) and the memory is as without it.
module rt_rec_bram #(
    parameter integer REC_WORDS = 14,      // words per record (NODE_WORDS, QNODE_WORDS, TRI_WORDS)
    parameter integer HDR_WORDS = 0,       // scene header words before record 0 (QHEADER_WORDS)
    parameter integer CAP       = 1024,    // records
    parameter integer AW        = 14,      // word-address bits of the write/read-back port
    parameter integer IDX_W     = 24,      // record index bits of the request
    parameter integer TAG_W     = 8,       // request tag bits
    parameter integer WORD_PORT = 0        // 1: the word read port (HDR_WORDS = 0)
) (
    input  wire                          clk,
    input  wire                          rst,
    // upload write port and MEMCRC read-back (word addresses)
    input  wire                          rd_waddr_i,
    input  wire                          we_i,
    input  wire [AW-1:0]                 waddr_i,
    input  wire [31:0]                   wdata_i,
    output wire [31:0]                   rdata_o,
    // record port: request
    input  wire                          req_valid_i,
    output wire                          req_ready_o,
    input  wire [IDX_W-1:0]              req_index_i,
    input  wire [TAG_W-1:0]              req_tag_i,
    // record port: response
    output wire                          resp_valid_o,
    input  wire                          resp_ready_i,
    output wire [REC_WORDS*32-1:0]       resp_data_o,
    output wire [TAG_W-1:0]              resp_tag_o,
    // word read port (WORD_PORT = 1)
    input  wire                          wrd_valid_i,
    output wire                          wrd_ready_o,
    input  wire [AW-1:0]                 wrd_addr_i,
    output wire                          wrd_valid_o,
    output wire [31:0]                   wrd_data_o,
    // scene header words (HDR_WORDS > 0), word k at bits 32k+31..32k
    output wire [HW*32-1:0]              hdr_o
);
    localparam integer HW    = (HDR_WORDS > 0) ? HDR_WORDS : 1;
    localparam integer RA    = (CAP > 1) ? $clog2(CAP) : 1;          // bank address bits
    localparam integer WK    = (REC_WORDS > 1) ? $clog2(REC_WORDS) : 1;
    localparam integer REC_W = REC_WORDS * 32;

    generate
        if (REC_WORDS < 1 || REC_WORDS > 16) begin : g_bad_rec
            rtunit_param_error_rt_rec_bram_record_words u_err();
        end
        if (CAP < 1 || HDR_WORDS < 0 || HDR_WORDS + CAP * REC_WORDS > (1 << AW)) begin : g_bad_cap
            rtunit_param_error_rt_rec_bram_capacity_exceeds_address u_err();
        end
        if (IDX_W < RA || TAG_W < 1) begin : g_bad_w
            rtunit_param_error_rt_rec_bram_index_or_tag_width u_err();
        end
        if (WORD_PORT != 0 && (WORD_PORT != 1 || HDR_WORDS != 0)) begin : g_bad_word_port
            rtunit_param_error_rt_rec_bram_word_port_needs_no_header u_err();
        end
    endgenerate

    // ---------------------------------------------------------------- word address split
    localparam [AW-1:0] HDR_A = HDR_WORDS[AW-1:0];
    wire          w_is_hdr;
    generate
        if (HDR_WORDS > 0) begin : g_has_hdr
            assign w_is_hdr = (waddr_i < HDR_A);
        end else begin : g_no_hdr
            assign w_is_hdr = 1'b0;
        end
    endgenerate
    wire [AW-1:0] w_off    = waddr_i - HDR_A;
    wire [AW-1:0] w_rec;
    wire [4:0]    w_word5;                                       // < REC_WORDS <= 16
    rt_rec_div #(.D(REC_WORDS), .AW(AW)) u_wdiv (.addr_i(w_off), .rec_o(w_rec), .word_o(w_word5));
    wire [WK-1:0] w_word   = w_word5[WK-1:0];

    // ---------------------------------------------------------------- header registers
    reg [31:0] hdr_q [0:HW-1];
    genvar gh;
    generate
        for (gh = 0; gh < HW; gh = gh + 1) begin : g_hdr
            // scene contents, like the banks: kept through a reset (an ABORT resets the core)
            always @(posedge clk) begin
                if (we_i && w_is_hdr && waddr_i == gh[AW-1:0]) hdr_q[gh] <= wdata_i;
            end
            assign hdr_o[32*gh +: 32] = (HDR_WORDS > 0) ? hdr_q[gh] : 32'd0;
        end
    endgenerate

    // ---------------------------------------------------------------- banks
    wire          s2_load;                       // stage 1 moves to the output register
    reg           v1_q, v2_q;
    reg  [TAG_W-1:0] tag1_q, tag2_q;
    wire          s1_free  = !v1_q || s2_load;
    wire          req_fire = req_valid_i && req_ready_o;
    wire          wp_take;                       // the word port reads the banks
    wire          wp_pri;                        // ... and the record port waits for it
    wire [RA-1:0] wp_rec;
    wire          rd_en    = req_fire || rd_waddr_i || wp_take;
    wire [RA-1:0] raddr    = rd_waddr_i ? w_rec[RA-1:0] :
                             wp_take ? wp_rec : req_index_i[RA-1:0];
    wire [REC_W-1:0] rd1;                        // bank read registers
    reg  [REC_W-1:0] out_q;

    genvar gb;
    generate
        for (gb = 0; gb < REC_WORDS; gb = gb + 1) begin : g_bank
            reg [31:0] mem [0:CAP-1];
            reg [31:0] rd_q;
            always @(posedge clk) begin
                if (we_i && !w_is_hdr && w_word == gb[WK-1:0]) mem[w_rec[RA-1:0]] <= wdata_i;
                if (rd_en) rd_q <= mem[raddr];
            end
            assign rd1[32*gb +: 32] = rd_q;
        end
    endgenerate

    assign s2_load     = v1_q && (!v2_q || resp_ready_i);
    assign req_ready_o = s1_free && !rd_waddr_i && !wp_pri;

    always @(posedge clk) begin
        if (rst) begin
            v1_q <= 1'b0;
            v2_q <= 1'b0;
        end else begin
            if (req_fire)     v1_q <= 1'b1;
            else if (s2_load) v1_q <= 1'b0;
            if (s2_load)           v2_q <= 1'b1;
            else if (resp_ready_i) v2_q <= 1'b0;
        end
    end
    always @(posedge clk) begin
        if (req_fire) tag1_q <= req_tag_i;
        if (s2_load) begin
            out_q  <= rd1;
            tag2_q <= tag1_q;
        end
    end
    assign resp_valid_o = v2_q;
    assign resp_data_o  = out_q;
    assign resp_tag_o   = tag2_q;

    // ---------------------------------------------------------------- word read port
    // the request register, split into (record, word); the banks' read register is free
    // when stage 1 holds nothing it still needs (s1_free), and its word is picked the cycle
    // after the read
    generate
        if (WORD_PORT == 1) begin : g_word
            reg          wp_q, wp_old_q, wv_q;
            reg [AW-1:0] wa_q;
            reg [WK-1:0] wword_q;
            wire [AW-1:0] wp_rec_a;
            wire [4:0]    wp_word5;
            rt_rec_div #(.D(REC_WORDS), .AW(AW)) u_rdiv (
                .addr_i(wa_q), .rec_o(wp_rec_a), .word_o(wp_word5));
            assign wp_rec      = wp_rec_a[RA-1:0];
            assign wp_pri      = wp_q && wp_old_q;
            assign wp_take     = wp_q && s1_free && !rd_waddr_i && (wp_pri || !req_valid_i);
            assign wrd_ready_o = !wp_q;
            assign wrd_valid_o = wv_q;
            assign wrd_data_o  = rd1[32*wword_q +: 32];
            always @(posedge clk) begin
                if (rst) begin
                    wp_q     <= 1'b0;
                    wp_old_q <= 1'b0;
                    wv_q     <= 1'b0;
                end else begin
                    if (wrd_valid_i && !wp_q) wp_q <= 1'b1;
                    else if (wp_take)         wp_q <= 1'b0;
                    wp_old_q <= wp_q && !wp_take;
                    wv_q     <= wp_take;
                end
            end
            always @(posedge clk) begin
                if (wrd_valid_i && !wp_q) wa_q <= wrd_addr_i;
                if (wp_take)              wword_q <= wp_word5[WK-1:0];
            end
            // verilator lint_off UNUSEDSIGNAL
            wire unused_wp = &{1'b0, wp_rec_a, wp_word5};
            // verilator lint_on UNUSEDSIGNAL
        end else begin : g_no_word
            // no word port: nothing takes the banks, nothing answers
            assign {wp_pri, wp_take, wrd_ready_o, wrd_valid_o} = 4'd0;
            assign wp_rec     = {RA{1'b0}};
            assign wrd_data_o = 32'd0;
            // verilator lint_off UNUSEDSIGNAL
            wire unused_wp = &{1'b0, wrd_valid_i, wrd_addr_i};
            // verilator lint_on UNUSEDSIGNAL
        end
    endgenerate

    // ---------------------------------------------------------------- MEMCRC read-back
    reg          rb_hdr_q;
    reg [WK-1:0] rb_word_q;
    reg [31:0]   rb_hdr_word_q;
    always @(posedge clk) begin
        rb_hdr_q      <= w_is_hdr;
        rb_word_q     <= w_word;
        rb_hdr_word_q <= hdr_q[(HDR_WORDS > 0 && w_is_hdr) ? waddr_i[$clog2(HW+1)-1:0] : 0];
    end
    assign rdata_o = rb_hdr_q ? rb_hdr_word_q : rd1[32*rb_word_q +: 32];

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, w_word5, w_rec, req_index_i};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
