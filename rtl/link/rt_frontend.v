`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// rt_frontend: the device's command front end, UART <-> frames <-> streams.
//
//   uart_rx -> RX byte FIFO -> frame_rx (sync/LEN/CRC into the frame buffer) -> cmd_exec
//   cmd_exec -> ray stream, scene memory write port, responses -> frame_tx -> TX FIFO -> uart_tx
//   hit stream -> frame_tx (HITS frames)
//
// Every received byte is written into the RX FIFO in the cycle it arrives (a UART cannot be
// held off); if the FIFO is full the byte is lost and rx_overflow_o is set (sticky until
// reset). The host's credit rule (docs/protocol.md) keeps that from happening: with at most
// RAY_QUEUE rays outstanding the ray queue always has room, so a RAYS frame is only ever held
// for the few cycles its rays take to unpack, and every other command is executed several
// times faster than its bytes arrive (two cycles per payload byte against 10*CLKS_PER_BIT);
// the only long wait is an answer queued behind a HITS frame on TX, which the RX FIFO (at
// least two maximum frames) plus the frame buffer (a third) absorbs.
//
// Statistics counters (32 bits, wrapping; zeroed by reset and by STATS with clear != 0):
// cycles, busy_cycles (core_busy_i high), node_visits and tri_tests (pulses), rays_in (ray
// stream transfers), hits_out (hit stream transfers). A clear loses no event: the counters
// restart from the events of the clearing cycle, which the reported snapshot excludes.
//
// The frame unit's link side (FRAME_UNIT = 1, docs/frame.md; with 0 none of it exists and the
// ports below are unused / constant 0): cmd_exec takes FRAME (frame_go_o, frame_cfg_o: the
// frame_req and camera bytes), LINE (to the line buffer), FSTATS and the table WRITEs
// (tbl_we_o at mem_addr_o, mem_tbl_o the table; MEMCRC reads tbl_rdata_i). The line buffer
// (rt_linebuf) takes the frame unit's pixels (pix_*, in rows below row_limit_o) and sends rows
// as LINE frames; a two-way arbiter in front of frame_tx's response port passes cmd_exec's
// answers and the line buffer's LINE / LINE_ACK frames whole, switching only between frames
// (cmd_exec first). FSTATS: primary_rays / shadow_rays count fray_primary_i / fray_shadow_i
// pulses, the rest are the line buffer's counters.
//
// idle_o is high when no character is being received or sent, the RX and TX FIFOs are empty,
// no frame is presented or executed, no response or HITS frame is being built and the hit
// source is empty (hit_valid_i low, hits_avail_i zero). A partially received frame waiting
// for its remaining bytes holds idle_o low until frame_rx's inter-byte timeout
// (RX_TIMEOUT_BYTES byte times) gives it up.
module rt_frontend #(
    parameter integer CLKS_PER_BIT  = 4,         // UART clock cycles per bit (>= 4)
    parameter integer CLOCK_HZ      = 12000000,  // reported in INFO
    parameter integer BAUD          = 3000000,   // reported in INFO
    // core configuration, reported in INFO; NODE_CAP/TRI_CAP also bound WRITE and SCENE
    parameter integer EXP_W         = 8,
    parameter integer MAN_W         = 23,
    parameter integer INTERSECTOR   = 0,
    parameter integer STACK_DEPTH   = 32,
    parameter integer NODE_CAP      = 1024,      // node records (each NODE_REC_W words)
    parameter integer NODE_REC_W    = 14,        // words per node record
    parameter integer NODE_HDR_W    = 0,         // node memory header words (quantized boxes)
    parameter integer TRI_CAP       = 1024,      // triangle records (each TRI_WORDS words)
    parameter integer TRI_REC_W     = 13,        // words per triangle-memory record (TRI_WORDS,
                                                 // TRI_IWORDS when indexed)
    parameter integer VTX_CAP       = 0,         // vertex memory (0: none; cmd_exec)
    parameter integer RAY_QUEUE     = 32,        // ray queue entries = host credits
    parameter integer HIT_QUEUE     = 32,        // hit queue entries
    // front end sizing
    parameter integer RX_FIFO_DEPTH = 2048,      // power of two >= 2*PROTO_MAX_PAYLOAD
    // a received frame that gets no byte for this many byte times is given up (rescanned)
    parameter integer RX_TIMEOUT_BYTES = 1024,
    parameter [127:0] NAME          = "fp32-mt", // configuration name for INFO
    parameter integer MEMCRC        = 1,         // 1: the MEMCRC command (scene memory CRC)
    parameter integer FRAME_UNIT    = 0          // 1: FRAME, LINE, FSTATS, tables, line buffer
) (
    input  wire         clk,
    input  wire         rst,           // synchronous, active high
    // UART pins
    input  wire         uart_rx_i,
    output wire         uart_tx_o,
    // ray stream to the ray queue: the ray record as one word (docs/architecture.md)
    output wire         ray_valid_o,
    input  wire         ray_ready_i,
    output wire [`RT_RAY_W-1:0] ray_data_o,
    // hit stream from the hit queue: the hit record as one word
    input  wire         hit_valid_i,
    output wire         hit_ready_o,
    input  wire [`RT_HIT_W-1:0] hit_data_i,
    input  wire [15:0]  hits_avail_i,  // hit queue occupancy (0 if unknown)
    // scene memory write port
    output wire         mem_we_o,
    output wire         mem_sel_o,     // 0 node memory, 1 triangle (or vertex) memory
    output wire         mem_vtx_o,     // the vertex memory (VTX_CAP > 0)
    output wire [31:0]  mem_addr_o,    // word address, range-checked
    output wire [31:0]  mem_wdata_o,
    // ABORT: one-cycle soft reset for the core side (frame_tx is reset with it here)
    output wire         abort_o,
    // MEMCRC: read both scene memories at mem_addr_o while mrd_o, core held off
    output wire         mrd_o,
    input  wire         core_idle_i,   // no ray in the core
    input  wire [31:0]  node_rdata_i,  // node memory word at mem_addr_o, a cycle later
    input  wire [31:0]  tri_rdata_i,
    // statistics inputs
    input  wire         core_busy_i,   // level: the core has a ray in flight
    input  wire         node_visit_i,  // pulse: one node record fetched
    input  wire         tri_test_i,    // pulse: one ray/triangle test
    input  wire [3:0]   cache_i,       // pulses {tri miss, tri hit, node miss, node hit}
                                       // of a cached scene memory (STATS; 0 without one)
    // frame unit (FRAME_UNIT = 1)
    output wire         frame_go_o,    // pulse: a FRAME was accepted (frame_cfg_o holds it)
    output wire [8*(FRAME_REQ_BYTES+CAMERA_BYTES)-1:0] frame_cfg_o,  // frame_req then camera
    output wire         frame_active_o,  // the line buffer has a frame in progress
    output wire [15:0]  row_limit_o,   // pixels of rows below this may be written
    input  wire         pix_valid_i,   // pixel stream into the line buffer
    output wire         pix_ready_o,
    input  wire [15:0]  pix_x_i,
    input  wire [15:0]  pix_y_i,
    input  wire [23:0]  pix_rgb_i,     // {b, g, r} codes
    input  wire         fray_primary_i,  // pulse: the unit made a camera ray (FSTATS)
    input  wire         fray_shadow_i,   // pulse: the unit made a shadow ray (FSTATS)
    output wire         tbl_we_o,      // table write at mem_addr_o, mem_wdata_o
    output wire [1:0]   mem_tbl_o,     // 1 MAT, 2 LIGHT, 3 TMAT (0: scene memories)
    input  wire [31:0]  tbl_rdata_i,   // table word at mem_addr_o, a cycle later (MEMCRC)
    // status
    output wire         idle_o,
    output wire         rx_overflow_o  // sticky: a received byte found the RX FIFO full
);

    // verilator lint_off UNUSEDPARAM
    // (the shared protocol header defines every protocol constant; each module uses a few)
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
    // verilator lint_on UNUSEDPARAM

    reg    rx_overflow_q;      // registered output
    assign rx_overflow_o = rx_overflow_q;

    localparam integer TX_FIFO_DEPTH = 16;
    localparam integer BAW = $clog2(PROTO_MAX_PAYLOAD);
    localparam integer TXC = $clog2(TX_FIFO_DEPTH) + 1;

    generate
        if (RX_FIFO_DEPTH < 2 * PROTO_MAX_PAYLOAD) begin : g_bad_rxd
            rtunit_param_error_rt_frontend_rx_fifo_depth u_err ();
        end
    endgenerate

    // ---------------- receive path ----------------
    wire       rxb_valid, rx_busy;
    wire [7:0] rxb_data;
    // A character with a bad stop bit is dropped by uart_rx; the frame it belonged to then
    // fails its CRC (or its LEN), which is how the host learns about it.
    // verilator lint_off UNUSEDSIGNAL
    wire       rx_frame_err;
    // verilator lint_on UNUSEDSIGNAL

    uart_rx #(.CLKS_PER_BIT(CLKS_PER_BIT)) u_uart_rx (
        .clk          (clk),
        .rst          (rst),
        .rx_i         (uart_rx_i),
        .data_valid_o (rxb_valid),
        .data_o       (rxb_data),
        .frame_err_o  (rx_frame_err),
        .busy_o       (rx_busy)
    );

    wire           rxf_in_ready, rxf_valid, rxf_ready, rxf_avail, rxf_commit, rxf_rewind;
    wire [7:0]     rxf_data;

    // frame_rx rescans a damaged frame from the byte after its sync: the RX FIFO keeps every
    // byte of the current candidate until frame_rx commits or rewinds
    rewind_fifo #(.WIDTH(8), .DEPTH(RX_FIFO_DEPTH)) u_rx_fifo (
        .clk         (clk),
        .rst         (rst),
        .in_valid_i  (rxb_valid),
        .in_ready_o  (rxf_in_ready),
        .in_data_i   (rxb_data),
        .out_valid_o (rxf_valid),
        .out_ready_i (rxf_ready),
        .out_data_o  (rxf_data),
        .commit_i    (rxf_commit),
        .rewind_i    (rxf_rewind),
        .avail_o     (rxf_avail)
    );

    always @(posedge clk) begin
        if (rst)
            rx_overflow_q <= 1'b0;
        else if (rxb_valid && !rxf_in_ready)
            rx_overflow_q <= 1'b1;
    end

    wire           fr_valid, fr_ready, fr_crc_ok, fr_too_long, frx_busy;
    wire [7:0]     fr_cmd, fr_seq, buf_data;
    wire [15:0]    fr_len;
    wire [BAW-1:0] buf_addr;

    frame_rx #(
        .MAX_PAYLOAD  (PROTO_MAX_PAYLOAD),
        .TIMEOUT_CLKS (RX_TIMEOUT_BYTES * 10 * CLKS_PER_BIT)
    ) u_frame_rx (
        .clk              (clk),
        .rst              (rst),
        .in_valid_i       (rxf_valid),
        .in_ready_o       (rxf_ready),
        .in_data_i        (rxf_data),
        .commit_o         (rxf_commit),
        .rewind_o         (rxf_rewind),
        .frame_valid_o    (fr_valid),
        .frame_ready_i    (fr_ready),
        .frame_cmd_o      (fr_cmd),
        .frame_seq_o      (fr_seq),
        .frame_len_o      (fr_len),
        .frame_crc_ok_o   (fr_crc_ok),
        .frame_too_long_o (fr_too_long),
        .buf_rd_addr_i    (buf_addr),
        .buf_rd_data_o    (buf_data),
        .busy_o           (frx_busy)
    );

    // ---------------- statistics ----------------
    reg  [31:0]  c_cycles_q, c_busy_q, c_nodes_q, c_tris_q, c_rays_q, c_hits_q;
    wire         stats_clear;
    wire         ray_fire = ray_valid_o && ray_ready_i;
    wire         hit_fire = hit_valid_i && hit_ready_o;
    wire [STATS_BYTES*8-1:0] stats_vec;
    reg  [31:0]  c_cache_q [0:3];        // node hits, node misses, tri hits, tri misses
    genvar gc;
    generate
        for (gc = 0; gc < 4; gc = gc + 1) begin : g_cache_ctr
            always @(posedge clk) begin
                if (rst)              c_cache_q[gc] <= 32'd0;
                else if (stats_clear) c_cache_q[gc] <= {31'd0, cache_i[gc]};
                else                  c_cache_q[gc] <= c_cache_q[gc] + {31'd0, cache_i[gc]};
            end
        end
    endgenerate
    assign stats_vec[8*STATS_OFF_NODE_HITS   +: 32] = c_cache_q[0];
    assign stats_vec[8*STATS_OFF_NODE_MISSES +: 32] = c_cache_q[1];
    assign stats_vec[8*STATS_OFF_TRI_HITS    +: 32] = c_cache_q[2];
    assign stats_vec[8*STATS_OFF_TRI_MISSES  +: 32] = c_cache_q[3];

    assign stats_vec[8*STATS_OFF_CYCLES      +: 32] = c_cycles_q;
    assign stats_vec[8*STATS_OFF_BUSY_CYCLES +: 32] = c_busy_q;
    assign stats_vec[8*STATS_OFF_NODE_VISITS +: 32] = c_nodes_q;
    assign stats_vec[8*STATS_OFF_TRI_TESTS   +: 32] = c_tris_q;
    assign stats_vec[8*STATS_OFF_RAYS_IN     +: 32] = c_rays_q;
    assign stats_vec[8*STATS_OFF_HITS_OUT    +: 32] = c_hits_q;

    always @(posedge clk) begin
        if (rst) begin
            c_cycles_q <= 32'd0;
            c_busy_q   <= 32'd0;
            c_nodes_q  <= 32'd0;
            c_tris_q   <= 32'd0;
            c_rays_q   <= 32'd0;
            c_hits_q   <= 32'd0;
        end else if (stats_clear) begin
            c_cycles_q <= 32'd1;
            c_busy_q   <= {31'd0, core_busy_i};
            c_nodes_q  <= {31'd0, node_visit_i};
            c_tris_q   <= {31'd0, tri_test_i};
            c_rays_q   <= {31'd0, ray_fire};
            c_hits_q   <= {31'd0, hit_fire};
        end else begin
            c_cycles_q <= c_cycles_q + 1'b1;
            c_busy_q   <= c_busy_q + {31'd0, core_busy_i};
            c_nodes_q  <= c_nodes_q + {31'd0, node_visit_i};
            c_tris_q   <= c_tris_q + {31'd0, tri_test_i};
            c_rays_q   <= c_rays_q + {31'd0, ray_fire};
            c_hits_q   <= c_hits_q + {31'd0, hit_fire};
        end
    end

    // ---------------- command execution ----------------
    wire       rsp_valid, rsp_ready, rsp_last, cx_busy;
    wire [7:0] rsp_data;
    wire       cx_valid, cx_ready, cx_last;      // cmd_exec's answers, before the arbiter
    wire [7:0] cx_data;
    wire [7:0] fr_seq_x;
    wire       lreq_valid, lreq_ready, fstats_clear;
    wire [15:0] lreq_ack, lreq_want;
    wire [8*FRAME_STATS_BYTES-1:0] fstats_vec;

    cmd_exec #(
        .MAX_PAYLOAD (PROTO_MAX_PAYLOAD),
        .EXP_W       (EXP_W),
        .MAN_W       (MAN_W),
        .INTERSECTOR (INTERSECTOR),
        .STACK_DEPTH (STACK_DEPTH),
        .NODE_CAP    (NODE_CAP),
        .NODE_REC_W  (NODE_REC_W),
        .NODE_HDR_W  (NODE_HDR_W),
        .TRI_CAP     (TRI_CAP),
        .TRI_REC_W   (TRI_REC_W),
        .VTX_CAP     (VTX_CAP),
        .CLOCK_HZ    (CLOCK_HZ),
        .BAUD        (BAUD),
        .RAY_QUEUE   (RAY_QUEUE),
        .HIT_QUEUE   (HIT_QUEUE),
        .NAME        (NAME),
        .MEMCRC      (MEMCRC),
        .FRAME_UNIT  (FRAME_UNIT)
    ) u_cmd_exec (
        .clk              (clk),
        .rst              (rst),
        .frame_valid_i    (fr_valid),
        .frame_ready_o    (fr_ready),
        .frame_cmd_i      (fr_cmd),
        .frame_seq_i      (fr_seq),
        .frame_len_i      (fr_len),
        .frame_crc_ok_i   (fr_crc_ok),
        .frame_too_long_i (fr_too_long),
        .buf_rd_addr_o    (buf_addr),
        .buf_rd_data_i    (buf_data),
        .rsp_valid_o      (cx_valid),
        .rsp_ready_i      (cx_ready),
        .rsp_data_o       (cx_data),
        .rsp_last_o       (cx_last),
        .ray_valid_o      (ray_valid_o),
        .ray_ready_i      (ray_ready_i),
        .ray_data_o       (ray_data_o),
        .mem_we_o         (mem_we_o),
        .mem_sel_o        (mem_sel_o),
        .mem_vtx_o        (mem_vtx_o),
        .mem_addr_o       (mem_addr_o),
        .mem_wdata_o      (mem_wdata_o),
        .stats_i          (stats_vec),
        .stats_clear_o    (stats_clear),
        .tx_idle_i        (!ftx_busy),
        .abort_o          (abort_o),
        .mrd_o            (mrd_o),
        .core_idle_i      (core_idle_i),
        .node_rdata_i     (node_rdata_i),
        .tri_rdata_i      (tri_rdata_i),
        .frame_go_o       (frame_go_o),
        .frame_cfg_o      (frame_cfg_o),
        .frame_seq_o      (fr_seq_x),
        .lreq_valid_o     (lreq_valid),
        .lreq_ready_i     (lreq_ready),
        .lreq_ack_o       (lreq_ack),
        .lreq_want_o      (lreq_want),
        .fstats_i         (fstats_vec),
        .fstats_clear_o   (fstats_clear),
        .tbl_we_o         (tbl_we_o),
        .mem_tbl_o        (mem_tbl_o),
        .tbl_rdata_i      (tbl_rdata_i),
        .busy_o           (cx_busy)
    );

    // ---------------- frame unit: line buffer, FSTATS, answer arbiter ----------------
    wire lb_valid, lb_idle;
    generate
        if (FRAME_UNIT != 0) begin : g_frame
            wire        lb_ready, lb_last;
            wire [7:0]  lb_data;
            wire [31:0] lb_pixels, lb_resent, lb_frames;
            reg  [31:0] c_prim_q, c_shadow_q;
            reg         arb_busy_q;     // a frame body is passing
            reg         arb_lb_q;       // ... and it is the line buffer's
            // between frames cmd_exec goes first; a body passes whole
            wire        arb_lb = arb_busy_q ? arb_lb_q : !cx_valid;
            wire [15:0] f_w = frame_cfg_o[8*FRAME_REQ_OFF_WIDTH +: 16];
            wire [15:0] f_h = frame_cfg_o[8*FRAME_REQ_OFF_HEIGHT +: 16];
            wire [7:0]  f_flags = frame_cfg_o[8*FRAME_REQ_OFF_FLAGS +: 8];

            rt_linebuf #(
                .MAX_WIDTH   (FRAME_MAX_WIDTH),
                .WINDOW      (FRAME_LINE_WINDOW),
                .MAX_PAYLOAD (PROTO_MAX_PAYLOAD)
            ) u_linebuf (
                .clk            (clk),
                .rst            (rst),
                .start_i        (frame_go_o),
                .start_frame_i  (fr_seq_x),
                .start_width_i  (f_w),
                .start_height_i (f_h),
                .start_flags_i  (f_flags),
                .abort_i        (abort_o),
                .active_o       (frame_active_o),
                .row_limit_o    (row_limit_o),
                .wr_valid_i     (pix_valid_i),
                .wr_ready_o     (pix_ready_o),
                .wr_x_i         (pix_x_i),
                .wr_y_i         (pix_y_i),
                .wr_rgb_i       (pix_rgb_i),
                .req_valid_i    (lreq_valid),
                .req_ready_o    (lreq_ready),
                .req_seq_i      (fr_seq_x),
                .req_ack_i      (lreq_ack),
                .req_want_i     (lreq_want),
                .out_valid_o    (lb_valid),
                .out_ready_i    (lb_ready),
                .out_data_o     (lb_data),
                .out_last_o     (lb_last),
                .stats_clear_i  (fstats_clear),
                .pixels_out_o   (lb_pixels),
                .lines_resent_o (lb_resent),
                .frames_o       (lb_frames)
            );

            always @(posedge clk) begin
                if (rst || abort_o) begin
                    arb_busy_q <= 1'b0;
                    arb_lb_q   <= 1'b0;
                end else if (rsp_valid && rsp_ready) begin
                    arb_busy_q <= !rsp_last;
                    arb_lb_q   <= arb_lb;
                end
            end
            assign rsp_valid = arb_lb ? lb_valid : cx_valid;
            assign rsp_data  = arb_lb ? lb_data : cx_data;
            assign rsp_last  = arb_lb ? lb_last : cx_last;
            assign cx_ready  = rsp_ready && !arb_lb;
            assign lb_ready  = rsp_ready && arb_lb;
            assign lb_idle   = !lb_valid;

            always @(posedge clk) begin
                if (rst || fstats_clear) begin
                    c_prim_q   <= 32'd0;
                    c_shadow_q <= 32'd0;
                end else begin
                    c_prim_q   <= c_prim_q + {31'd0, fray_primary_i};
                    c_shadow_q <= c_shadow_q + {31'd0, fray_shadow_i};
                end
            end
            assign fstats_vec[8*FRAME_STATS_OFF_PRIMARY_RAYS +: 32] = c_prim_q;
            assign fstats_vec[8*FRAME_STATS_OFF_SHADOW_RAYS  +: 32] = c_shadow_q;
            assign fstats_vec[8*FRAME_STATS_OFF_PIXELS_OUT   +: 32] = lb_pixels;
            assign fstats_vec[8*FRAME_STATS_OFF_LINES_RESENT +: 32] = lb_resent;
            assign fstats_vec[8*FRAME_STATS_OFF_FRAMES       +: 32] = lb_frames;
        end else begin : g_no_frame
            assign rsp_valid      = cx_valid;
            assign rsp_data       = cx_data;
            assign rsp_last       = cx_last;
            assign cx_ready       = rsp_ready;
            assign lb_valid       = 1'b0;
            assign lb_idle        = 1'b1;
            assign lreq_ready     = 1'b0;
            assign frame_active_o = 1'b0;
            assign row_limit_o    = 16'd0;
            assign pix_ready_o    = 1'b0;
            assign fstats_vec     = {8*FRAME_STATS_BYTES{1'b0}};
            // verilator lint_off UNUSEDSIGNAL
            wire unused_nofr = &{1'b0, pix_valid_i, pix_x_i, pix_y_i, pix_rgb_i, fray_primary_i,
                                 fray_shadow_i, fr_seq_x, lreq_valid, fstats_clear, lreq_ack,
                                 lreq_want, lb_valid};
            // verilator lint_on UNUSEDSIGNAL
        end
    endgenerate

    // ---------------- transmit path ----------------
    wire       txb_valid, txb_ready, ftx_busy;
    wire [7:0] txb_data;

    // ABORT resets frame_tx in a cycle it is between frames (no frame is cut): the hit queue
    // it would be reading from is emptied in the same cycle
    frame_tx #(.MAX_PAYLOAD(PROTO_MAX_PAYLOAD)) u_frame_tx (
        .clk          (clk),
        .rst          (rst || abort_o),
        .rsp_valid_i  (rsp_valid),
        .rsp_ready_o  (rsp_ready),
        .rsp_data_i   (rsp_data),
        .rsp_last_i   (rsp_last),
        .hit_valid_i  (hit_valid_i),
        .hit_ready_o  (hit_ready_o),
        .hit_data_i   (hit_data_i),
        .hits_avail_i (hits_avail_i),
        .tx_valid_o   (txb_valid),
        .tx_ready_i   (txb_ready),
        .tx_data_o    (txb_data),
        .busy_o       (ftx_busy)
    );

    wire           txf_valid, txf_ready;
    wire [7:0]     txf_data;
    wire [TXC-1:0] txf_count;

    sync_fifo #(.WIDTH(8), .DEPTH(TX_FIFO_DEPTH)) u_tx_fifo (
        .clk         (clk),
        .rst         (rst),
        .in_valid_i  (txb_valid),
        .in_ready_o  (txb_ready),
        .in_data_i   (txb_data),
        .out_valid_o (txf_valid),
        .out_ready_i (txf_ready),
        .out_data_o  (txf_data),
        .count_o     (txf_count)
    );

    wire tx_busy;
    uart_tx #(.CLKS_PER_BIT(CLKS_PER_BIT)) u_uart_tx (
        .clk        (clk),
        .rst        (rst),
        .in_valid_i (txf_valid),
        .in_ready_o (txf_ready),
        .in_data_i  (txf_data),
        .tx_o       (uart_tx_o),
        .busy_o     (tx_busy)
    );

    assign idle_o = !rx_busy && !tx_busy && !rxf_avail &&
                    (txf_count == {TXC{1'b0}}) && !frx_busy && !cx_busy && !ftx_busy &&
                    !hit_valid_i && (hits_avail_i == 16'd0) && lb_idle;
endmodule
`default_nettype wire
