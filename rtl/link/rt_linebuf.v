`default_nettype none
// rt_linebuf: the frame unit's line buffer: pixels in by (x, y), rows out as LINE frames,
// each row kept until the host acknowledges it (docs/frame.md "Line buffer, LINE frames,
// exactly once"; docs/protocol.md "Frames on the chip"; model: rtunit.link.linebuf).
//
// Holds WINDOW rows of up to MAX_WIDTH pixels (24-bit sRGB codes, {b, g, r}) in one simple
// dual-port block RAM: the rows [base, base + WINDOW) of the frame, row y in slot y % WINDOW.
//
// Driving it:
//  * start_i (one cycle) begins a frame: start_frame_i (the FRAME's seq, line_hdr.frame),
//    start_width_i (1..MAX_WIDTH), start_height_i (>= 1), start_flags_i (FRAME flags: RGB565
//    selects two bytes a pixel). Any frame in progress is forgotten, and so is a LINE request
//    not yet answered (LINE is idempotent: the host asks again). abort_i (one cycle) ends
//    the frame and drops a pending request too. Neither decides anything in its cycle; a LINE
//    frame already leaving is finished (its header names the old frame; frame_tx needs the
//    whole body).
//  * wr_*: the pixel stream (valid/ready). A pixel is taken only when its row is in the
//    window: wr_ready_o = active and base <= wr_y_i < row_limit_o. Each pixel of the frame is
//    written once, with wr_x_i < width (other x are taken and dropped). The writer must not
//    hold a pixel of a row at or beyond row_limit_o in front of pixels of window rows: it
//    makes rays only for pixels whose row is below row_limit_o (that is how the window paces
//    rendering to the link).
//  * req_*: LINE requests (valid/ready), their fields already decoded by cmd_exec: seq,
//    ack, want (line_req). One is held at a time (req_ready_o low while one waits, and
//    while start_i or abort_i). At the
//    next frame boundary its ack releases the rows below min(ack, rows sent) (never moving
//    back), then it is answered, echoing its seq: want 0xFFFF -> LINE_ACK [OK]; a window row
//    already sent -> that row's LINE frames again (lines_resent_o + 1); a window row not yet
//    sent -> LINE_ACK [OK]; anything else -> ERROR [OUT_OF_RANGE]. The frame ends when every
//    row is released (frames_o + 1).
//  * out_*: frame bodies for frame_tx, the shape of its rsp_* port: cmd, seq, len (u16 LE),
//    payload; out_last_o on the final byte (frame_tx adds sync and CRC). A request's answer
//    goes first; else the next row not yet sent, once complete and in the window, leaves as
//    LINE frames: line_hdr (frame, y, x0, n, flags) then n pixels (r g b, or RGB565 u16 LE),
//    split at x0 every PER pixels (what fits MAX_PAYLOAD after the header). LINE frames carry
//    a running 8-bit count as seq. out_valid_o does not depend on out_ready_i; out_data_o and
//    out_last_o are stable while out_valid_o waits.
//  * pixels_out_o, lines_resent_o, frames_o: FSTATS counters (wrap); stats_clear_i zeroes
//    them.
module rt_linebuf #(
    parameter integer MAX_WIDTH   = 1024,   // pixels per row at most (FRAME_MAX_WIDTH)
    parameter integer WINDOW      = 4,      // rows kept (FRAME_LINE_WINDOW); a power of two
    parameter integer MAX_PAYLOAD = 1024    // frame payload limit (PROTO_MAX_PAYLOAD)
) (
    input  wire        clk,
    input  wire        rst,              // synchronous, active high
    // frame control
    input  wire        start_i,
    input  wire [7:0]  start_frame_i,
    input  wire [15:0] start_width_i,
    input  wire [15:0] start_height_i,
    input  wire [7:0]  start_flags_i,
    input  wire        abort_i,
    output wire        active_o,         // a frame is in progress
    output wire [15:0] row_limit_o,      // rows below this may be written now
    // pixels
    input  wire        wr_valid_i,
    output wire        wr_ready_o,
    input  wire [15:0] wr_x_i,
    input  wire [15:0] wr_y_i,
    input  wire [23:0] wr_rgb_i,         // {b, g, r} codes
    // LINE requests
    input  wire        req_valid_i,
    output wire        req_ready_o,
    input  wire [7:0]  req_seq_i,
    input  wire [15:0] req_ack_i,
    input  wire [15:0] req_want_i,
    // frame bodies (to frame_tx)
    output wire        out_valid_o,
    input  wire        out_ready_i,
    output reg  [7:0]  out_data_o,
    output wire        out_last_o,
    // counters
    input  wire        stats_clear_i,
    output reg  [31:0] pixels_out_o,
    output reg  [31:0] lines_resent_o,
    output reg  [31:0] frames_o
);
    // verilator lint_off UNUSEDPARAM
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
    // verilator lint_on UNUSEDPARAM

    localparam integer XW   = (MAX_WIDTH > 1) ? $clog2(MAX_WIDTH) : 1;   // x in a slot
    localparam integer SW   = (WINDOW > 1) ? $clog2(WINDOW) : 1;         // slot number
    localparam integer CNTW = $clog2(MAX_WIDTH + 1);                     // pixels in a row
    localparam integer AW   = XW + SW;
    localparam integer HB   = LINE_HDR_BYTES;
    localparam integer PER888 = (MAX_PAYLOAD - HB) / 3;                  // pixels per frame
    localparam integer PER565 = (MAX_PAYLOAD - HB) / 2;
    localparam [15:0]  NO_WANT = 16'hFFFF;

    generate
        if (WINDOW < 2 || (1 << SW) != WINDOW) begin : g_bad_window
            rtunit_param_error_rt_linebuf_window u_err ();
        end
        if (MAX_WIDTH < 1 || MAX_WIDTH > 65535) begin : g_bad_width
            rtunit_param_error_rt_linebuf_max_width u_err ();
        end
        if (PER888 < 1 || MAX_PAYLOAD > 65535 || HB != 8 || PROTO_MAX_PAYLOAD < MAX_PAYLOAD)
        begin : g_bad_payload
            rtunit_param_error_rt_linebuf_payload u_err ();
        end
    endgenerate
    localparam [31:0] PER888_32 = PER888;
    localparam [31:0] PER565_32 = PER565;
    localparam [31:0] WIN32     = WINDOW;
    localparam [31:0] HB32      = HB;
    localparam [16:0] WIN17     = WIN32[16:0];

    // ------------------------------------------------------------------ frame state
    reg         active_q;
    reg  [7:0]  frame_q;
    reg  [15:0] width_q, height_q;
    reg         rgb565_q;
    reg  [7:0]  flags_q;
    reg  [15:0] base_q;          // oldest row not acknowledged
    reg  [15:0] sent_q;          // rows sent at least once (they leave in order)
    reg  [CNTW-1:0] cnt_q [0:WINDOW-1];   // pixels written per slot

    wire [16:0] lim17  = {1'b0, base_q} + WIN17;
    wire [15:0] limit  = (lim17 > {1'b0, height_q}) ? height_q : lim17[15:0];
    assign active_o    = active_q;
    assign row_limit_o = active_q ? limit : 16'd0;

    // ------------------------------------------------------------------ pixel RAM
    (* no_rw_check *)
    reg [23:0] mem [0:(1 << AW)-1];
    wire          wr_in_win = active_q && (wr_y_i >= base_q) && (wr_y_i < limit);
    assign wr_ready_o = wr_in_win;
    wire          wr_fire  = wr_valid_i && wr_in_win;
    wire          wr_keep  = wr_fire && (wr_x_i < width_q);
    wire [SW-1:0] wr_slot  = wr_y_i[SW-1:0];
    wire [AW-1:0] wr_addr  = {wr_slot, wr_x_i[XW-1:0]};

    always @(posedge clk) begin
        if (wr_keep)
            mem[wr_addr] <= wr_rgb_i;
    end

    reg           rd_en;
    reg  [AW-1:0] rd_addr;
    reg  [23:0]   pix_q;         // the pixel being sent (registered RAM read)
    always @(posedge clk) begin
        if (rd_en)
            pix_q <= mem[rd_addr];
    end

    // ------------------------------------------------------------------ requests
    reg         req_pend_q;
    reg  [7:0]  rseq_q;
    reg  [15:0] rack_q, rwant_q;
    assign req_ready_o = !req_pend_q && !start_i && !abort_i;

    // ------------------------------------------------------------------ output
    localparam [2:0] S_IDLE  = 3'd0,   // between frames: the next decision
                     S_SHORT = 3'd1,   // LINE_ACK or ERROR: cmd seq len(1) status
                     S_HDR   = 3'd2,   // a LINE frame's cmd, seq, len, line_hdr
                     S_RD    = 3'd3,   // reading the next pixel from the RAM
                     S_PIX   = 3'd4;   // its bytes
    reg  [2:0]  state_q;
    reg  [3:0]  hidx_q;          // header byte
    reg  [1:0]  bidx_q;          // byte of the pixel
    reg  [7:0]  lseq_q;          // LINE frame count (their seq)
    reg  [7:0]  scmd_q, sseq_q, sst_q;   // the short answer
    reg  [15:0] row_q;           // row being sent
    reg  [7:0]  oframe_q;        // its frame number, flags and length (latched per row)
    reg  [7:0]  oflags_q;
    reg         o565_q;
    reg  [15:0] owidth_q;
    reg  [15:0] x0_q, n_q, len_q, xi_q;   // segment start, pixels, LEN, pixel index

    // the decision at a frame boundary (S_IDLE)
    wire [15:0] ack_c  = (rack_q > sent_q) ? sent_q : rack_q;
    wire [15:0] nb     = (active_q && ack_c > base_q) ? ack_c : base_q;   // base after ack
    wire [16:0] nlim17 = {1'b0, nb} + WIN17;
    wire [15:0] nlimit = (nlim17 > {1'b0, height_q}) ? height_q : nlim17[15:0];
    wire        n_done = active_q && (nb >= height_q);                    // frame ends
    wire        n_act  = active_q && !n_done;
    wire        d_ack  = (rwant_q == NO_WANT) ||
                         (n_act && rwant_q >= sent_q && rwant_q < nlimit);
    wire        d_rsnd = !d_ack && n_act && rwant_q >= nb && rwant_q < sent_q;
    wire [SW-1:0] nxt_slot = sent_q[SW-1:0];
    wire        row_ready = active_q && (sent_q < limit) &&
                            ({{(16-CNTW){1'b0}}, cnt_q[nxt_slot]} == width_q);

    // a segment of row r from x: n = min(PER, width - x), LEN = HB + n * bpp
    wire [15:0] per    = o565_q ? PER565_32[15:0] : PER888_32[15:0];
    wire [15:0] left   = owidth_q - x0_q;
    wire [15:0] seg_n  = (left > per) ? per : left;
    wire [15:0] seg_len = HB32[15:0] + (o565_q ? {seg_n[14:0], 1'b0}
                                               : ({seg_n[14:0], 1'b0} + seg_n));

    wire out_fire = out_valid_o && out_ready_i;
    assign out_valid_o = (state_q == S_SHORT) || (state_q == S_HDR) || (state_q == S_PIX);
    wire   pix_last_byte = o565_q ? (bidx_q == 2'd1) : (bidx_q == 2'd2);
    wire   seg_end  = (state_q == S_PIX) && pix_last_byte && (xi_q + 16'd1 == n_q);
    assign out_last_o = ((state_q == S_SHORT) && (hidx_q == 4'd4)) || seg_end;

    // the header byte hidx_q: cmd, seq, len lo, len hi, then line_hdr by its offsets
    wire [31:0] hoff = {28'd0, hidx_q} - 32'd4;     // line_hdr byte (when hidx_q >= 4)
    reg  [7:0] hdr_byte;
    always @* begin
        hdr_byte = 8'h00;
        case (hidx_q)
            4'd0: hdr_byte = RESP_LINE;
            4'd1: hdr_byte = lseq_q;
            4'd2: hdr_byte = len_q[7:0];
            4'd3: hdr_byte = len_q[15:8];
            default: begin
                if (hoff == LINE_HDR_OFF_FRAME)      hdr_byte = oframe_q;
                else if (hoff == LINE_HDR_OFF_Y)     hdr_byte = row_q[7:0];
                else if (hoff == LINE_HDR_OFF_Y + 1) hdr_byte = row_q[15:8];
                else if (hoff == LINE_HDR_OFF_X0)    hdr_byte = x0_q[7:0];
                else if (hoff == LINE_HDR_OFF_X0 + 1) hdr_byte = x0_q[15:8];
                else if (hoff == LINE_HDR_OFF_N)     hdr_byte = n_q[7:0];
                else if (hoff == LINE_HDR_OFF_N + 1) hdr_byte = n_q[15:8];
                else if (hoff == LINE_HDR_OFF_FLAGS) hdr_byte = oflags_q;
            end
        endcase
    end

    // pixel bytes: r g b, or RGB565 LE: {g[4:2], b[7:3]}, {r[7:3], g[7:5]}
    wire [7:0] pr = pix_q[7:0], pg = pix_q[15:8], pb = pix_q[23:16];
    reg  [7:0] pix_byte;
    always @* begin
        if (o565_q)
            pix_byte = (bidx_q == 2'd0) ? {pg[4:2], pb[7:3]} : {pr[7:3], pg[7:5]};
        else
            pix_byte = (bidx_q == 2'd0) ? pr : (bidx_q == 2'd1) ? pg : pb;
    end

    always @* begin
        case (state_q)
            S_SHORT: out_data_o = (hidx_q == 4'd0) ? scmd_q : (hidx_q == 4'd1) ? sseq_q :
                                  (hidx_q == 4'd2) ? 8'd1 : (hidx_q == 4'd3) ? 8'd0 : sst_q;
            S_HDR:   out_data_o = hdr_byte;
            S_PIX:   out_data_o = pix_byte;
            default: out_data_o = 8'h00;
        endcase
    end

    always @* begin
        rd_en   = (state_q == S_RD);
        rd_addr = {row_q[SW-1:0], xi_q[XW-1:0] + x0_q[XW-1:0]};
    end

    // slots released by the decision: rows [base_q, nb)
    wire [15:0] nrel = nb - base_q;
    integer s;

    always @(posedge clk) begin
        if (rst) begin
            active_q <= 1'b0;
            frame_q <= 8'd0; width_q <= 16'd0; height_q <= 16'd0;
            rgb565_q <= 1'b0; flags_q <= 8'd0;
            base_q <= 16'd0; sent_q <= 16'd0;
            req_pend_q <= 1'b0; rseq_q <= 8'd0; rack_q <= 16'd0; rwant_q <= 16'd0;
            state_q <= S_IDLE; hidx_q <= 4'd0; bidx_q <= 2'd0; lseq_q <= 8'd0;
            scmd_q <= 8'd0; sseq_q <= 8'd0; sst_q <= 8'd0;
            row_q <= 16'd0; oframe_q <= 8'd0; oflags_q <= 8'd0; o565_q <= 1'b0;
            owidth_q <= 16'd0; x0_q <= 16'd0; n_q <= 16'd0; len_q <= 16'd0; xi_q <= 16'd0;
            pixels_out_o <= 32'd0; lines_resent_o <= 32'd0; frames_o <= 32'd0;
            for (s = 0; s < WINDOW; s = s + 1)
                cnt_q[s] <= {CNTW{1'b0}};
        end else begin
            // pixel counts per slot
            if (wr_keep)
                cnt_q[wr_slot] <= cnt_q[wr_slot] + 1'b1;
            // LINE requests
            if (req_valid_i && req_ready_o) begin
                req_pend_q <= 1'b1;
                rseq_q <= req_seq_i; rack_q <= req_ack_i; rwant_q <= req_want_i;
            end
            if (stats_clear_i) begin
                pixels_out_o <= 32'd0; lines_resent_o <= 32'd0; frames_o <= 32'd0;
            end
            case (state_q)
                S_IDLE: begin
                    hidx_q <= 4'd0;
                    bidx_q <= 2'd0;
                    xi_q   <= 16'd0;
                    x0_q   <= 16'd0;
                    oframe_q <= frame_q; oflags_q <= flags_q; o565_q <= rgb565_q;
                    owidth_q <= width_q;
                    if (start_i || abort_i) begin
                        // no decision while the frame changes (below)
                    end else if (req_pend_q) begin
                        req_pend_q <= 1'b0;
                        base_q <= nb;
                        for (s = 0; s < WINDOW; s = s + 1)
                            if ({{(16-SW){1'b0}}, s[SW-1:0] - base_q[SW-1:0]} < nrel)
                                cnt_q[s] <= {CNTW{1'b0}};
                        if (n_done) begin
                            active_q <= 1'b0;
                            if (!stats_clear_i) frames_o <= frames_o + 1'b1;
                        end
                        sseq_q <= rseq_q;
                        if (d_rsnd) begin
                            row_q <= rwant_q;
                            if (!stats_clear_i) lines_resent_o <= lines_resent_o + 1'b1;
                            state_q <= S_HDR;
                        end else begin
                            scmd_q <= d_ack ? RESP_LINE_ACK : RESP_ERROR;
                            sst_q  <= d_ack ? ST_OK : ST_OUT_OF_RANGE;
                            state_q <= S_SHORT;
                        end
                    end else if (row_ready) begin
                        row_q   <= sent_q;
                        sent_q  <= sent_q + 1'b1;
                        state_q <= S_HDR;
                    end
                end
                S_SHORT: begin
                    if (out_fire) begin
                        hidx_q <= hidx_q + 1'b1;
                        if (hidx_q == 4'd4)
                            state_q <= S_IDLE;
                    end
                end
                S_HDR: begin
                    if (hidx_q == 4'd0) begin   // the segment's figures, before LEN leaves
                        n_q   <= seg_n;
                        len_q <= seg_len;
                    end
                    if (out_fire) begin
                        hidx_q <= hidx_q + 1'b1;
                        if (hidx_q == HB32[3:0] + 4'd3) begin
                            xi_q    <= 16'd0;
                            state_q <= S_RD;
                        end
                    end
                end
                S_RD: begin
                    bidx_q  <= 2'd0;
                    state_q <= S_PIX;
                end
                S_PIX: begin
                    if (out_fire) begin
                        bidx_q <= bidx_q + 1'b1;
                        if (pix_last_byte) begin
                            xi_q <= xi_q + 1'b1;
                            if (seg_end) begin
                                lseq_q <= lseq_q + 1'b1;
                                if (!stats_clear_i) pixels_out_o <= pixels_out_o + {16'd0, n_q};
                                hidx_q <= 4'd0;
                                if (x0_q + n_q < owidth_q) begin
                                    x0_q    <= x0_q + n_q;
                                    state_q <= S_HDR;
                                end else begin
                                    state_q <= S_IDLE;
                                end
                            end else begin
                                state_q <= S_RD;
                            end
                        end
                    end
                end
                default: state_q <= S_IDLE;
            endcase
            // a new frame, or none (no decision was made in this cycle)
            if (start_i) begin
                active_q <= 1'b1;
                frame_q  <= start_frame_i;
                width_q  <= start_width_i;
                height_q <= start_height_i;
                flags_q  <= start_flags_i;
                rgb565_q <= (start_flags_i & FRAME_FLAG_RGB565) != 8'd0;
                base_q   <= 16'd0;
                sent_q   <= 16'd0;
                req_pend_q <= 1'b0;
                for (s = 0; s < WINDOW; s = s + 1)
                    cnt_q[s] <= {CNTW{1'b0}};
            end else if (abort_i) begin
                active_q   <= 1'b0;
                req_pend_q <= 1'b0;
            end
        end
    end
`ifdef FORMAL
    // ---------------------------------------------------------------------------------------
    // Properties (SymbiYosys, formal/rt_linebuf.sby). The environment: reset in the first
    // cycle; start_i and abort_i only between frame bodies (state S_IDLE) with a legal size;
    // the writer gives each pixel once (a row's pixels in x order: wr_x_i is the row's count
    // so far) and only for rows below row_limit_o; LINE requests arbitrary. Proved:
    //  * the window never overflows: base <= sent <= min(height, base + WINDOW);
    //  * no row is dropped before it is acknowledged: base only moves forward, never past the
    //    largest ack received, and every row in [base, sent) is held complete (its slot's
    //    count is the width), as is the row being sent;
    //  * a tracked pixel (f_x, f_y) keeps its value in the RAM while its row is in the window,
    //    and a LINE frame of its row carries exactly that value;
    //  * the output stream: valid and data held while not taken, a body's length is 4 + LEN,
    //    a LINE frame's pixels are its row's [x0, x0 + n) with n <= PER and x0 + n <= width.
    // ---------------------------------------------------------------------------------------
    `include "formal_past.vh"
    always @* begin
        if (start_i || abort_i) assume(state_q == S_IDLE);
        if (start_i) begin
            assume(start_width_i >= 16'd1 && start_width_i <= MAX_WIDTH);
            assume(start_height_i >= 16'd1 && start_height_i <= 16'd6);
        end
        if (wr_valid_i) begin
            assume(wr_x_i == {{(16-CNTW){1'b0}}, cnt_q[wr_y_i[SW-1:0]]});
            assume(wr_x_i < width_q);
        end
    end

    (* anyconst *) reg [15:0] f_x;
    (* anyconst *) reg [15:0] f_y;
    reg  [23:0] f_val;
    reg         f_have;                 // the tracked pixel was written in this frame
    reg  [15:0] f_ackmax;               // the largest ack taken in this frame
    reg  [15:0] f_bytes;                // bytes of the current body taken so far
    reg  [15:0] f_len;                  // its LEN
    wire [AW-1:0] f_addr = {f_y[SW-1:0], f_x[XW-1:0]};
    wire [23:0] f_mem = mem[f_addr];
    wire [23:0] f_cur = mem[{row_q[SW-1:0], x0_q[XW-1:0] + xi_q[XW-1:0]}];   // being sent
    wire [15:0] f_bpp = o565_q ? 16'd2 : 16'd3;
    always @(posedge clk) begin
        if (rst) begin
            f_have <= 1'b0; f_ackmax <= 16'd0; f_bytes <= 16'd0; f_len <= 16'd0;
        end else begin
            if (wr_keep && wr_x_i == f_x && wr_y_i == f_y) begin
                f_have <= 1'b1;
                f_val  <= wr_rgb_i;
            end
            if (req_valid_i && req_ready_o && req_ack_i > f_ackmax)
                f_ackmax <= req_ack_i;
            if (start_i) begin                 // (no request is taken in this cycle)
                f_have <= 1'b0;
                f_ackmax <= 16'd0;
            end
            if (out_fire) begin
                f_bytes <= out_last_o ? 16'd0 : f_bytes + 16'd1;
                if (f_bytes == 16'd2) f_len[7:0] <= out_data_o;
                if (f_bytes == 16'd3) f_len[15:8] <= out_data_o;
            end
        end
    end

    integer fs;
    always @* begin
        if (f_past_valid && !rst) begin
            // the window
            assert(base_q <= sent_q);
            assert(sent_q <= limit);
            if (active_q) assert(base_q < height_q);
            assert(height_q <= 16'd6 && width_q <= MAX_WIDTH);
            if (active_q) assert(width_q >= 16'd1);
            // nothing released unacknowledged; held rows complete
            assert(base_q <= f_ackmax);
            if (req_pend_q) assert(rack_q <= f_ackmax);
            for (fs = 0; fs < WINDOW; fs = fs + 1) begin
                assert(cnt_q[fs] <= width_q);
                if (active_q && ((fs - base_q[SW-1:0]) & (WINDOW - 1)) < sent_q - base_q)
                    assert(cnt_q[fs] == width_q);
                if (!active_q) assert(cnt_q[fs] == 0 || width_q != 0);
            end
            // the tracked pixel
            if (active_q && f_have)
                assert(f_x < width_q && f_y < limit);
            if (active_q && f_have && f_y >= base_q) begin
                assert(f_mem == f_val);
                assert({{(16-CNTW){1'b0}}, cnt_q[f_y[SW-1:0]]} > f_x);
            end
            if (state_q == S_PIX && active_q) assert(pix_q == f_cur);
            if (active_q && !f_have && f_y >= base_q && f_y < limit && f_x < width_q)
                assert({{(16-CNTW){1'b0}}, cnt_q[f_y[SW-1:0]]} <= f_x);
            // the body being sent
            assert(req_ready_o == (!req_pend_q && !start_i && !abort_i));
            case (state_q)
                S_IDLE:  assert(f_bytes == 16'd0);
                S_SHORT: begin
                    assert(f_bytes == {12'd0, hidx_q} && hidx_q <= 4'd4);
                    if (hidx_q >= 4'd3) assert(f_len[7:0] == 8'd1);
                    if (hidx_q >= 4'd4) assert(f_len == 16'd1);
                end
                S_HDR: begin
                    assert(f_bytes == {12'd0, hidx_q} && hidx_q <= 4'd11);
                    assert(x0_q < owidth_q);
                    if (hidx_q >= 4'd1) assert(n_q == seg_n && len_q == seg_len);
                    if (hidx_q >= 4'd3) assert(f_len[7:0] == len_q[7:0]);
                    if (hidx_q >= 4'd4) assert(f_len == len_q);
                end
                S_RD, S_PIX: begin
                    assert(n_q == seg_n && len_q == seg_len && f_len == len_q);
                    assert(xi_q < n_q && x0_q + n_q <= owidth_q);
                    assert(f_bytes == 16'd12 + (o565_q ? {xi_q[14:0], 1'b0}
                                                       : {xi_q[14:0], 1'b0} + xi_q) +
                                      ((state_q == S_PIX) ? {14'd0, bidx_q} : 16'd0));
                    if (state_q == S_PIX) assert(bidx_q < f_bpp[1:0]);
                end
                default: assert(1'b0);
            endcase
            if (state_q == S_HDR || state_q == S_RD || state_q == S_PIX) begin
                assert(owidth_q == width_q && o565_q == rgb565_q && oframe_q == frame_q);
                if (state_q != S_HDR || hidx_q >= 4'd1) assert(n_q >= 16'd1 && n_q <= per);
                if (active_q) begin
                    assert(row_q >= base_q && row_q < sent_q);
                    assert({{(16-CNTW){1'b0}}, cnt_q[row_q[SW-1:0]]} == width_q);
                end
            end
            if (state_q == S_PIX && active_q && f_have && row_q == f_y && x0_q + xi_q == f_x)
                assert(pix_q == f_val);
            if (out_valid_o && out_last_o)
                assert(f_bytes + 16'd1 == 16'd4 + ((f_bytes >= 16'd4) ? f_len : 16'd1));
        end
    end
    always @(posedge clk) begin
        if (f_past_valid && !rst && !$past(rst)) begin
            if ($past(out_valid_o && !out_ready_i)) begin
                assert(out_valid_o);
                assert(out_data_o == $past(out_data_o) && out_last_o == $past(out_last_o));
            end
            if (!$past(start_i)) assert(base_q >= $past(base_q));
        end
    end
`endif
endmodule
`default_nettype wire
