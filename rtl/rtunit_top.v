`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
`include "sdram_timing.vh"
// rtunit_top: the whole device behind one UART - front end, ray and hit queues, the traversal
// core and the two scene memories. Board tops (boards/*.v) add only clocking, reset
// synchronization and pins; the simulator (sim/) Verilates this module as the board.
//
//   uart_rx_i -> rt_frontend -> ray queue (RAY_QUEUE) -> rt_core -> hit queue (HIT_QUEUE)
//                     |                                   |  ^          |
//                     +-- scene writes --> node / triangle scene_ram    +--> rt_frontend -> uart_tx_o
//
// CORE = 1 puts rt_core_mt (many rays in flight) on two rt_rec_bram record memories in place
// of rt_core and scene_ram; the streams, the upload and MEMCRC ports stay the same.
//
// FRAME_UNIT = 1 adds the frame unit (rt_frame, docs/frame.md; MEM_STYLE 0, either core):
// a second ray source in front of the core (an arbiter alternating between the host's rays
// and the unit's; on rt_core it holds its choice while the core traces, since rt_core reads
// the ray in place, rt_core_mt copies a ray when it takes it), the core's results with id bit
// FRAME_ID_BIT go to rt_frame with the hit's record index (rt_core_mt's results come in any
// order: the routing is by id), the others to the hit queue. rt_frame reads triangle record
// words on the triangle memory's word port between the core's requests: scene_ram's port
// when the core has no request (CORE 0), rt_rec_bram's word read port (CORE 1: a free cycle
// of the record port, or the second cycle a word request waits). With FRAME_UNIT = 0
// nothing of it exists and the device is as before.
//
// Driving it: hold rst high for at least one clock after power-up, then talk the protocol of
// docs/protocol.md on the UART pins (8N1, CLKS_PER_BIT clocks per bit). idle_o is high when a
// further clock can change nothing until a new character arrives (the simulator uses it to
// stop clocking); led_o shows activity for a board's LEDs.
module rtunit_top #(
    // UART timing and what INFO reports about the clock
    parameter integer CLKS_PER_BIT = 4,          // clock cycles per UART bit (>= 4)
    parameter integer CLOCK_HZ     = 12000000,   // core clock, reported in INFO
    parameter integer BAUD         = 3000000,    // UART rate, reported in INFO
    // arithmetic configuration (docs/arithmetic.md)
    parameter integer EXP_W        = 8,          // float exponent bits
    parameter integer MAN_W        = 23,         // float fraction bits
    parameter integer INTERSECTOR  = 0,          // 0: Moller-Trumbore, 1: watertight
    parameter integer QBOX         = 0,          // 1: quantized node records (q16; fp32 only)
    parameter [127:0] NAME         = "fp32-mt",  // configuration name reported in INFO
    // capacities
    parameter integer NODE_CAP     = 1024,       // node memory size in NODE_WORDS-word records
                                                 // (QBOX: holds more, smaller records)
    parameter integer TRI_CAP      = 1024,       // triangle records
    parameter integer RAY_QUEUE    = 32,         // rays the host may have outstanding (credits)
    parameter integer RAY_FIFO     = 1,          // 1: a RAY_QUEUE-entry ray queue in block RAM;
                                                 // 0: none - the front end's ray register feeds
                                                 //    the core and outstanding rays wait in the
                                                 //    RX FIFO (RAY_QUEUE rays <= one frame)
    parameter integer HIT_QUEUE    = 32,         // hit queue entries
    parameter integer STACK_DEPTH  = 32,         // traversal stack entries
    // scene memory implementation (same request/response port either way)
    parameter integer TRI_RF       = 0,          // rt_tri register file: 0 flip-flops, 1 block
                                                 // RAM (one cycle more per operation, fewer LUTs)
    parameter integer MEM_STYLE    = 0,          // 0: inferred RAM (scene_ram; EBR/DP16KD)
                                                 // 1: an iCE40 UP SPRAM pair per memory
                                                 //    (scene_ram SPRAM = 1, <= 16384 words each)
                                                 // 2: SDRAM behind record caches
                                                 //    (rt_scene_sdram; ULX3S), rt_core through
                                                 //    rt_rec_words; the sdram_* ports
                                                 //    (VTX_CAP > 0: indexed triangles,
                                                 //    rt_tri_gather on the triangle port)
    // core
    parameter integer CORE         = 0,          // 0: rt_core (one ray at a time) on scene_ram
                                                 // 1: rt_core_mt (N_CTX rays in flight) on
                                                 //    rt_rec_bram (watertight)
    parameter integer N_CTX        = 32,         // rt_core_mt ray contexts
    parameter integer BOX_FOLD     = 1,          // rt_core_mt BOX_FOLD / TRI_FOLD: a node /
    parameter integer TRI_FOLD     = 1,          // triangle test per FOLD cycles (fp_lanes)
    // MEM_STYLE 2: cache sizes (records) and SDRAM set-up
    parameter integer SD_NODE_LINES = 512,       // node cache lines
    parameter integer SD_TRI_LINES  = 512,       // triangle cache lines
    parameter integer SD_NODE_PIN   = 256,       // pinned node records (top of the tree)
    parameter integer SD_TRI_PIN    = 0,         // pinned triangle records
    parameter integer SD_MISSES     = 4,         // outstanding line fills per cache
    parameter integer SD_COL_W      = 9,         // SDRAM columns: 9 (32 MB), 10 (64 MB)
    parameter integer SD_RD_DELAY   = 0,         // read input stages (clock phase)
    parameter integer SD_T_INIT_NS  = 200_000,   // SDRAM power-up wait
    parameter integer SD_NODE_WORDS = 0,         // SDRAM words of the node memory (0: NODE_CAP
                                                 // NODE_WORDS-word records); its records at a
                                                 // power-of-two stride, a header stride if q16
    parameter integer VTX_CAP       = 0,         // indexed triangles (watertight): vertices of
                                                 // the vertex memory; 0: whole records
    parameter integer SD_VTX_LINES  = 512,       // vertex cache lines
    // core pipelining
    parameter integer ADD_STAGES   = 2,          // fp_add latency
    parameter integer MUL_STAGES   = 2,          // fp_mul latency
    // link reliability
    parameter integer MEMCRC       = 1,          // 1: MEMCRC command (device CRC of scene
                                                 //    memory, checked after upload); 0: none
    // frames on the chip
    parameter integer FRAME_UNIT   = 0,          // 1: the frame unit (FRAME, LINE, FSTATS)
    parameter integer FRAME_PATHS  = 4           // its path contexts (a power of two)
) (
    input  wire       clk,
    input  wire       rst,          // synchronous, active high
    // UART pins (idle high)
    input  wire       uart_rx_i,
    output wire       uart_tx_o,
    // status
    output wire       idle_o,       // nothing to do until the next received character
    output wire [3:0] led_o,        // {heartbeat, rx overflow, link active, core busy}
    // SDRAM pins (MEM_STYLE 2; constant otherwise): the command bus (sdram_timing.vh), DQ split
    output wire [`SDRAM_CMD_W-1:0] sdram_cmd_o,
    output wire [15:0] sdram_dq_o,
    output wire        sdram_dq_oe_o,
    input  wire [15:0] sdram_dq_i
);
    `include "rt_protocol.vh"

    // node records the memory holds in this layout, and their size (INFO, WRITE/SCENE checks)
    localparam integer NODE_REC_W   = (QBOX == 1) ? QNODE_WORDS : NODE_WORDS;
    localparam integer NODE_HDR_W   = (QBOX == 1) ? QHEADER_WORDS : 0;
    localparam integer NODE_STRIDE  = 1 << $clog2(NODE_REC_W);   // in SDRAM (rt_rec_cache)
    localparam integer NODE_REC_CAP = (SD_NODE_WORDS > 0)
        ? SD_NODE_WORDS / NODE_STRIDE - ((NODE_HDR_W > 0) ? 1 : 0)
        : (NODE_CAP * NODE_WORDS - NODE_HDR_W) / NODE_REC_W;
    localparam integer NODE_WORDS_ALL = (SD_NODE_WORDS > 0)
        ? NODE_REC_CAP * NODE_REC_W + NODE_HDR_W : NODE_CAP * NODE_WORDS;
    localparam integer TRI_WORDS_ALL  = TRI_CAP * TRI_WORDS;
    localparam integer NODE_AW = $clog2(NODE_WORDS_ALL);
    localparam integer TRI_AW  = $clog2(TRI_WORDS_ALL);
    // indexed triangles: the triangle memory's records (index records) and the vertex memory
    localparam integer TRI_MEM_W = (VTX_CAP > 0) ? TRI_IWORDS : TRI_WORDS;
    localparam integer TRI_UAW   = $clog2(TRI_CAP * TRI_MEM_W);     // upload address bits
    localparam integer VTX_AW    = (VTX_CAP > 0) ? $clog2(VTX_CAP * VTX_WORDS) : 1;
    localparam integer VTX_IW    = (VTX_CAP > 1) ? $clog2(VTX_CAP) : 1;
    localparam integer ISECT_WT  = {24'd0, ISECT_WATERTIGHT};
    localparam integer RQ_CW   = $clog2(RAY_QUEUE) + 1;
    localparam integer HQ_CW   = $clog2(HIT_QUEUE) + 1;
    // the frame unit's record index bits (rt_frame TIW; rt_core_mt REC_IW: 0 without it)
    localparam integer FR_TIW  = (TRI_CAP > 8) ? $clog2(TRI_CAP) : 3;
    localparam integer REC_IW  = (FRAME_UNIT != 0) ? FR_TIW : 0;

    generate
        if (NODE_CAP < 1 || TRI_CAP < 1) begin : g_bad_cap
            rtunit_param_error_rtunit_top_capacity u_err();
        end
        if (CORE != 0 && (CORE != 1 || MEM_STYLE != 0)) begin : g_bad_core
            rtunit_param_error_rtunit_top_core_1_needs_mem_style_0 u_err();
        end
        if (MEM_STYLE < 0 || MEM_STYLE > 2) begin : g_bad_mem_style
            rtunit_param_error_rtunit_top_mem_style u_err();
        end
        if ((VTX_CAP != 0 || SD_NODE_WORDS != 0) && MEM_STYLE != 2) begin : g_bad_sd_layout
            rtunit_param_error_rtunit_top_indexed_and_node_words_need_mem_style_2 u_err();
        end
        if (VTX_CAP != 0 && INTERSECTOR != ISECT_WT) begin : g_bad_indexed
            rtunit_param_error_rtunit_top_indexed_triangles_need_watertight u_err();
        end
        if (RAY_FIFO != 0 && RAY_FIFO != 1) begin : g_bad_ray_fifo
            rtunit_param_error_rtunit_top_ray_fifo u_err();
        end
        if (RAY_FIFO == 0 && RAY_QUEUE * RAY_BYTES > PROTO_MAX_PAYLOAD) begin : g_bad_rq_nofifo
            rtunit_param_error_rtunit_top_ray_credits_exceed_one_frame u_err();
        end
        if (HQ_CW > 16) begin : g_bad_hq
            rtunit_param_error_rtunit_top_hit_queue_too_deep u_err();
        end
        if (FRAME_UNIT != 0 && (FRAME_UNIT != 1 || MEM_STYLE != 0)) begin : g_bad_frame
            rtunit_param_error_rtunit_top_frame_unit_needs_mem_style_0 u_err();
        end
    endgenerate

    // ------------------------------------------------------------------ front end
    wire         fe_ray_valid, fe_ray_ready;
    wire [`RT_RAY_W-1:0] fe_ray_data;
    wire         fe_hit_valid, fe_hit_ready;
    wire [`RT_HIT_W-1:0] fe_hit_data;
    wire         mem_we, mem_sel, mem_vtx;
    wire [31:0]  mem_addr, mem_wdata;
    wire         core_busy, node_visit, tri_test;
    wire         fe_idle, rx_overflow;
    // ABORT (a one-cycle pulse from the front end): soft reset of everything behind the front
    // end - ray queue, core, hit queue, the scene memories' read side
    wire         fe_abort;
    wire         core_rst = rst || fe_abort;
    // MEMCRC: the front end reads the scene memories at its write address; no ray enters
    // the core meanwhile (it starts once the core is idle)
    wire         fe_mrd;
    wire [31:0]  node_resp_data, tri_resp_data;
    wire [31:0]  node_crc_data, tri_crc_data;     // MEMCRC read data (the read port's data
                                                  // but in MEM_STYLE 2)
    wire         mem_rd_ok;                       // MEMCRC may read (SDRAM: prefetched)
    wire         mem_busy;                        // scene memory work pending (MEM_STYLE 2)
    wire [3:0]   mem_cache;                       // cache {tri miss, hit, node miss, hit}
    wire [HQ_CW-1:0] hq_count;
    wire [15:0]  hits_avail = {{(16-HQ_CW){1'b0}}, hq_count};
    // STATS busy_cycles counts the cycles the core works on a ray: a finished result waiting
    // for room in the hit queue (the link is the bottleneck) is not work.
    wire         core_hit_valid, core_hit_ready;
    wire         core_working = core_busy && !(core_hit_valid && !core_hit_ready);
    // the frame unit (FRAME_UNIT = 1; constant 0 otherwise)
    wire         fr_go, fr_active, fr_pix_valid, fr_pix_ready, fr_prim, fr_shadow, fr_busy;
    wire [8*(FRAME_REQ_BYTES+CAMERA_BYTES)-1:0] fr_cfg;
    wire [15:0]  fr_row_limit, fr_pix_x, fr_pix_y;
    wire [23:0]  fr_pix_rgb;
    wire         fr_tbl_we;
    wire [1:0]   fr_mem_tbl;
    wire [31:0]  fr_tbl_rdata;
    wire [META_INDEX_BITS-1:0] core_hit_rec;
    // rt_rec_bram's triangle word read port (CORE 1 with the frame unit; constant otherwise)
    wire         tw_ready, tw_valid;
    wire [31:0]  tw_data;

    rt_frontend #(
        .CLKS_PER_BIT(CLKS_PER_BIT), .CLOCK_HZ(CLOCK_HZ), .BAUD(BAUD),
        .EXP_W(EXP_W), .MAN_W(MAN_W), .INTERSECTOR(INTERSECTOR), .STACK_DEPTH(STACK_DEPTH),
        .NODE_CAP(NODE_REC_CAP), .NODE_REC_W(NODE_REC_W), .NODE_HDR_W(NODE_HDR_W),
        .TRI_CAP(TRI_CAP), .TRI_REC_W(TRI_MEM_W), .VTX_CAP(VTX_CAP),
        .RAY_QUEUE(RAY_QUEUE), .HIT_QUEUE(HIT_QUEUE),
        .NAME(NAME), .MEMCRC(MEMCRC), .FRAME_UNIT(FRAME_UNIT)
    ) u_frontend (
        .clk(clk), .rst(rst),
        .uart_rx_i(uart_rx_i), .uart_tx_o(uart_tx_o),
        .ray_valid_o(fe_ray_valid), .ray_ready_i(fe_ray_ready), .ray_data_o(fe_ray_data),
        .hit_valid_i(fe_hit_valid), .hit_ready_o(fe_hit_ready), .hit_data_i(fe_hit_data),
        .hits_avail_i(hits_avail),
        .mem_we_o(mem_we), .mem_sel_o(mem_sel), .mem_vtx_o(mem_vtx), .mem_addr_o(mem_addr),
        .mem_wdata_o(mem_wdata), .abort_o(fe_abort), .mrd_o(fe_mrd), .core_idle_i(!core_busy && mem_rd_ok && !fr_busy),
        .node_rdata_i(node_crc_data), .tri_rdata_i(tri_crc_data),
        .core_busy_i(core_working), .node_visit_i(node_visit), .tri_test_i(tri_test),
        .cache_i(mem_cache),
        .frame_go_o(fr_go), .frame_cfg_o(fr_cfg), .frame_active_o(fr_active),
        .row_limit_o(fr_row_limit), .pix_valid_i(fr_pix_valid), .pix_ready_o(fr_pix_ready),
        .pix_x_i(fr_pix_x), .pix_y_i(fr_pix_y), .pix_rgb_i(fr_pix_rgb),
        .fray_primary_i(fr_prim), .fray_shadow_i(fr_shadow),
        .tbl_we_o(fr_tbl_we), .mem_tbl_o(fr_mem_tbl), .tbl_rdata_i(fr_tbl_rdata),
        .idle_o(fe_idle), .rx_overflow_o(rx_overflow)
    );

    // ------------------------------------------------------------------ queues
    // The queues store only the bits the core reads or writes: the low W bits of each float
    // word, the id, the ray's any-hit flag and the result's four flag bits and 16-bit counts
    // (RQ_W = 8W+33, HQ_W = 3W+100 instead of RT_RAY_W and RT_HIT_W). The dropped bits are zero
    // (result) or ignored by the core (ray), so the words are zero-extended on the way out.
    localparam integer W    = 1 + EXP_W + MAN_W;
    localparam integer RQ_W = 8 * W + 33;
    localparam integer HQ_W = 3 * W + 100;
    wire [RQ_W-1:0]  rq_in, rq_out;
    wire [HQ_W-1:0]  hq_in, hq_out;
    wire [`RT_RAY_W-1:0] rq_data;
    wire [`RT_HIT_W-1:0] core_hit_data;
    // byte offsets of the ray's eight floats (ox .. tmax) and the hit's three (t, u, v)
    function integer ray_float_off;
        input integer k;
        case (k)
            0:       ray_float_off = RAY_OFF_OX;
            1:       ray_float_off = RAY_OFF_OY;
            2:       ray_float_off = RAY_OFF_OZ;
            3:       ray_float_off = RAY_OFF_DX;
            4:       ray_float_off = RAY_OFF_DY;
            5:       ray_float_off = RAY_OFF_DZ;
            6:       ray_float_off = RAY_OFF_TMIN;
            default: ray_float_off = RAY_OFF_TMAX;
        endcase
    endfunction
    function integer hit_float_off;
        input integer k;
        case (k)
            0:       hit_float_off = HIT_OFF_T;
            1:       hit_float_off = HIT_OFF_U;
            default: hit_float_off = HIT_OFF_V;
        endcase
    endfunction
    genvar gf;
    generate
        if (W > 32) begin : g_bad_w
            rtunit_param_error_rtunit_top_float_wider_than_32 u_err();
        end
        for (gf = 0; gf < 8; gf = gf + 1) begin : g_rq_f
            assign rq_in[W*gf +: W] = fe_ray_data[8*ray_float_off(gf) +: W];
            if (W < 32) begin : g_pad
                assign rq_data[8*ray_float_off(gf) +: 32] = {{(32-W){1'b0}}, rq_out[W*gf +: W]};
            end else begin : g_nopad
                assign rq_data[8*ray_float_off(gf) +: 32] = rq_out[W*gf +: W];
            end
        end
        for (gf = 0; gf < 3; gf = gf + 1) begin : g_hq_f
            assign hq_in[36 + W*gf +: W] = core_hit_data[8*hit_float_off(gf) +: W];
            if (W < 32) begin : g_pad
                assign fe_hit_data[8*hit_float_off(gf) +: 32] =
                    {{(32-W){1'b0}}, hq_out[36 + W*gf +: W]};
            end else begin : g_nopad
                assign fe_hit_data[8*hit_float_off(gf) +: 32] = hq_out[36 + W*gf +: W];
            end
        end
    endgenerate
    // ray: 8 floats, id, any-hit flag (RAY_FLAG_ANY_HIT, the flags' bit 0)
    assign rq_in[8*W +: 33] = {fe_ray_data[8*RAY_OFF_FLAGS], fe_ray_data[8*RAY_OFF_ID +: 32]};
    assign rq_data[8*RAY_OFF_ID +: 32]   = rq_out[8*W +: 32];
    assign rq_data[8*RAY_OFF_FLAGS +: 8] = {7'd0, rq_out[8*W + 32]};
    // result: id, flags[3:0] (hit, overflow, invalid, budget), t u v, prim, nodes, tris
    assign hq_in[0 +: 36]          = {core_hit_data[8*HIT_OFF_FLAGS +: 4],
                                      core_hit_data[8*HIT_OFF_ID +: 32]};
    assign hq_in[36 + 3*W +: 64]   = {core_hit_data[8*HIT_OFF_TRIS +: 16],
                                      core_hit_data[8*HIT_OFF_NODES +: 16],
                                      core_hit_data[8*HIT_OFF_PRIM +: 32]};
    assign fe_hit_data[8*HIT_OFF_ID +: 32]    = hq_out[0 +: 32];
    assign fe_hit_data[8*HIT_OFF_FLAGS +: 8]  = {4'd0, hq_out[32 +: 4]};
    assign fe_hit_data[8*HIT_OFF_PRIM +: 32]  = hq_out[36 + 3*W +: 32];
    assign fe_hit_data[8*HIT_OFF_NODES +: 16] = hq_out[36 + 3*W + 32 +: 16];
    assign fe_hit_data[8*HIT_OFF_TRIS +: 16]  = hq_out[36 + 3*W + 48 +: 16];
    // verilator lint_off UNUSEDSIGNAL
    wire unused_q_bits = &{1'b0, fe_ray_data, core_hit_data};
    // verilator lint_on UNUSEDSIGNAL

    wire         rq_valid, rq_ready;
    wire         rq_empty;
    wire         core_ray_valid;
    wire         core_ray_ready;
    wire [`RT_RAY_W-1:0] core_ray_data;     // rq_data, or the frame unit's ray
    // the frame unit's side of the core (FRAME_UNIT = 1)
    wire         fr_ray_valid, fr_ray_ready, fr_hit_valid, fr_hit_ready;
    wire [`RT_RAY_W-1:0] fr_ray_data;
    wire         hq_in_valid, hq_in_ready;
    generate
        if (RAY_FIFO == 1) begin : g_ray_queue
            wire [RQ_CW-1:0] rq_count;
            sync_fifo #(.WIDTH(RQ_W), .DEPTH(RAY_QUEUE)) u_ray_queue (
                .clk(clk), .rst(core_rst),
                .in_valid_i(fe_ray_valid), .in_ready_o(fe_ray_ready), .in_data_i(rq_in),
                .out_valid_o(rq_valid), .out_ready_i(rq_ready), .out_data_o(rq_out),
                .count_o(rq_count)
            );
            assign rq_empty = (rq_count == {RQ_CW{1'b0}});
        end else begin : g_no_ray_queue
            // the front end holds one ray in its assembly register (stable until taken, as
            // AXI-Stream requires), which the core reads in place
            assign rq_valid     = fe_ray_valid;
            assign fe_ray_ready = rq_ready;
            assign rq_out       = rq_in;
            assign rq_empty     = !fe_ray_valid;
        end
    endgenerate

    sync_fifo #(.WIDTH(HQ_W), .DEPTH(HIT_QUEUE)) u_hit_queue (
        .clk(clk), .rst(core_rst),
        .in_valid_i(hq_in_valid), .in_ready_o(hq_in_ready), .in_data_i(hq_in),
        .out_valid_o(fe_hit_valid), .out_ready_i(fe_hit_ready), .out_data_o(hq_out),
        .count_o(hq_count)
    );

    // ------------------------------------------------------------------ core
    // rt_core's word ports to the scene memories (CORE=1 connects its own: unused there)
    // verilator lint_off UNUSEDSIGNAL
    wire              node_req_valid, node_req_ready, node_resp_valid;
    wire [NODE_AW-1:0] node_req_addr;

    wire              tri_req_valid, tri_req_ready, tri_resp_valid;
    wire [TRI_AW-1:0] tri_req_addr;
    // verilator lint_on UNUSEDSIGNAL


    generate
        if (CORE == 0) begin : g_seq_core
            rt_core #(
                .EXP_W(EXP_W), .MAN_W(MAN_W), .NODE_AW(NODE_AW), .TRI_AW(TRI_AW),
                .STACK_DEPTH(STACK_DEPTH), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
                .INTERSECTOR(INTERSECTOR), .TRI_RF(TRI_RF), .QBOX(QBOX),
                // a well-formed BVH visits each record at most once: the node memory bounds the steps
                .STEP_BUDGET(NODE_REC_CAP < 65535 ? NODE_REC_CAP : 65535)
            ) u_core (
                .clk(clk), .rst(core_rst),
                .ray_valid_i(core_ray_valid), .ray_ready_o(core_ray_ready), .ray_data_i(core_ray_data),
                .hit_valid_o(core_hit_valid), .hit_ready_i(core_hit_ready), .hit_data_o(core_hit_data),
                .node_req_valid_o(node_req_valid), .node_req_ready_i(node_req_ready),
                .node_req_addr_o(node_req_addr),
                .node_resp_valid_i(node_resp_valid), .node_resp_data_i(node_resp_data),
                .tri_req_valid_o(tri_req_valid), .tri_req_ready_i(tri_req_ready),
                .tri_req_addr_o(tri_req_addr),
                .tri_resp_valid_i(tri_resp_valid), .tri_resp_data_i(tri_resp_data),
                .busy_o(core_busy), .node_visit_o(node_visit), .tri_test_o(tri_test),
                .hit_rec_o(core_hit_rec)
            );
        end
    endgenerate

    // ------------------------------------------------------------------ scene memories
    // The front end range-checks addresses against NODE_CAP/TRI_CAP before writing.
    generate
        if (CORE != 1) begin : g_no_word       // (rt_rec_bram's word port: g_mt)
            assign tw_ready = 1'b0;
            assign tw_valid = 1'b0;
            assign tw_data  = 32'd0;
        end
        if (MEM_STYLE != 2) begin : g_sdram_off
            assign node_crc_data = node_resp_data;
            assign tri_crc_data  = tri_resp_data;
            assign mem_rd_ok     = 1'b1;
            assign mem_busy      = 1'b0;
            assign mem_cache     = 4'd0;
            // dqm high, a and ba 0, deselected, cke low
            assign sdram_cmd_o   = {2'b11, {(`SDRAM_CMD_W-7){1'b0}}, 4'b1111, 1'b0};
            assign sdram_dq_o    = 16'd0;
            assign sdram_dq_oe_o = 1'b0;
            // verilator lint_off UNUSEDSIGNAL
            wire unused_dq = &{1'b0, sdram_dq_i};
            // verilator lint_on UNUSEDSIGNAL
        end
        if (CORE == 1) begin : g_mt
            // rt_core_mt on record-port memories (one record per cycle; docs/architecture.md
            // "Scene memory"); the word-address port serves the upload and MEMCRC read-back
            localparam integer CW = $clog2(N_CTX);
            localparam integer IW = META_INDEX_BITS;
            wire               n_req_valid, n_req_ready, n_resp_valid, n_resp_ready;
            wire [IW-1:0]      n_req_index;
            wire [CW-1:0]      n_req_tag, n_resp_tag;
            wire [NODE_REC_W*32-1:0] n_resp_data;
            wire               t_req_valid, t_req_ready, t_resp_valid, t_resp_ready;
            wire [IW-1:0]      t_req_index;
            wire [CW+REC_IW:0] t_req_tag, t_resp_tag;  // {record bits, last, context}
            wire [TRI_WORDS*32-1:0] t_resp_data;
            wire [((NODE_HDR_W > 0) ? NODE_HDR_W : 1)*32-1:0] n_hdr;  // q16 scene header
            wire [QHEADER_WORDS*32-1:0] core_hdr;
            wire [31:0]        t_hdr;                 // triangles have no header
            wire               p_setup, p_box, p_tri;  // unit probes (rtunit bench)
            wire               n_wrd_ready, n_wrd_valid;   // (the node memory has no
            wire [31:0]        n_wrd_data;                 // word read port)
            rt_rec_bram #(.REC_WORDS(NODE_REC_W), .HDR_WORDS(NODE_HDR_W), .CAP(NODE_REC_CAP),
                          .AW(NODE_AW), .IDX_W(IW), .TAG_W(CW)) u_node_ram (
                .clk(clk), .rst(core_rst), .rd_waddr_i(fe_mrd),
                .we_i(mem_we && !mem_sel), .waddr_i(mem_addr[NODE_AW-1:0]), .wdata_i(mem_wdata),
                .rdata_o(node_resp_data),
                .req_valid_i(n_req_valid), .req_ready_o(n_req_ready), .req_index_i(n_req_index),
                .req_tag_i(n_req_tag), .resp_valid_o(n_resp_valid), .resp_ready_i(n_resp_ready),
                .resp_data_o(n_resp_data), .resp_tag_o(n_resp_tag),
                .wrd_valid_i(1'b0), .wrd_ready_o(n_wrd_ready), .wrd_addr_i({NODE_AW{1'b0}}),
                .wrd_valid_o(n_wrd_valid), .wrd_data_o(n_wrd_data), .hdr_o(n_hdr)
            );
            if (QBOX == 1) begin : g_hdr
                assign core_hdr = n_hdr;
            end else begin : g_nohdr
                assign core_hdr = {(QHEADER_WORDS*32){1'b0}};
            end
            rt_rec_bram #(.REC_WORDS(TRI_WORDS), .HDR_WORDS(0), .CAP(TRI_CAP),
                          .AW(TRI_AW), .IDX_W(IW), .TAG_W(CW + 1 + REC_IW),
                          .WORD_PORT(FRAME_UNIT)) u_tri_ram (
                .clk(clk), .rst(core_rst), .rd_waddr_i(fe_mrd),
                .we_i(mem_we && mem_sel), .waddr_i(mem_addr[TRI_AW-1:0]), .wdata_i(mem_wdata),
                .rdata_o(tri_resp_data),
                .req_valid_i(t_req_valid), .req_ready_o(t_req_ready), .req_index_i(t_req_index),
                .req_tag_i(t_req_tag), .resp_valid_o(t_resp_valid), .resp_ready_i(t_resp_ready),
                .resp_data_o(t_resp_data), .resp_tag_o(t_resp_tag),
                .wrd_valid_i(fr_trq_valid), .wrd_ready_o(tw_ready), .wrd_addr_i(fr_trq_addr),
                .wrd_valid_o(tw_valid), .wrd_data_o(tw_data), .hdr_o(t_hdr)
            );
            rt_core_mt #(
                .EXP_W(EXP_W), .MAN_W(MAN_W), .N_CTX(N_CTX), .STACK_DEPTH(STACK_DEPTH),
                .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES), .INTERSECTOR(INTERSECTOR),
                .BOX_FOLD(BOX_FOLD), .TRI_FOLD(TRI_FOLD),
                .QBOX(QBOX), .STEP_BUDGET(NODE_REC_CAP < 65535 ? NODE_REC_CAP : 65535),
                .RAY_W(RAY_BYTES * 8), .HIT_W(HIT_BYTES * 8), .NREC_W(NODE_REC_W * 32),
                .TREC_W(TRI_WORDS * 32), .IDX_W(IW), .REC_IW(REC_IW)
            ) u_core (
                .clk(clk), .rst(core_rst),
                .ray_valid_i(core_ray_valid), .ray_ready_o(core_ray_ready),
                .ray_data_i(core_ray_data),
                .hit_valid_o(core_hit_valid), .hit_ready_i(core_hit_ready),
                .hit_data_o(core_hit_data), .hit_rec_o(core_hit_rec),
                .node_req_valid_o(n_req_valid), .node_req_ready_i(n_req_ready),
                .node_req_index_o(n_req_index), .node_req_tag_o(n_req_tag),
                .node_resp_valid_i(n_resp_valid), .node_resp_ready_o(n_resp_ready),
                .node_resp_data_i(n_resp_data), .node_resp_tag_i(n_resp_tag),
                .node_hdr_i(core_hdr),
                .tri_req_valid_o(t_req_valid), .tri_req_ready_i(t_req_ready),
                .tri_req_index_o(t_req_index), .tri_req_tag_o(t_req_tag),
                .tri_resp_valid_i(t_resp_valid), .tri_resp_ready_o(t_resp_ready),
                .tri_resp_data_i(t_resp_data), .tri_resp_tag_i(t_resp_tag),
                .busy_o(core_busy), .node_visit_o(node_visit), .tri_test_o(tri_test),
                .setup_busy_o(p_setup), .box_busy_o(p_box), .tri_busy_o(p_tri)
            );
            wire unused_mt = &{1'b0, n_hdr, t_hdr, p_setup, p_box, p_tri, n_wrd_ready,
                               n_wrd_valid, n_wrd_data};
        end else if (MEM_STYLE == 2) begin : g_sdram
            // rt_core's word ports onto the caches' record ports
            localparam integer NIW = (NODE_REC_CAP > 1) ? $clog2(NODE_REC_CAP) : 1;
            localparam integer TIW = (TRI_CAP > 1) ? $clog2(TRI_CAP) : 1;
            wire               nr_valid, nr_ready, nr_rvalid, nr_rready;
            wire [NIW-1:0]     nr_index;
            wire               nr_tag, nr_rtag;
            wire [NODE_REC_W*32-1:0] nr_data;
            wire [NODE_HDR_W*32+31:0] nr_hdr;
            wire               tr_valid, tr_ready, tr_rvalid, tr_rready;
            wire [TIW-1:0]     tr_index;
            wire               tr_tag, tr_rtag;
            wire [TRI_WORDS*32-1:0] tr_data;
            wire [1:0]         sd_hit, sd_miss;
            wire               sd_ovf, sd_mrdy;
            wire [31:0]        sd_rdata;
            rt_rec_words #(.REC_WORDS(NODE_REC_W), .HDR_WORDS(NODE_HDR_W), .AW(NODE_AW),
                           .IDX_W(NIW), .TAG_W(1)) u_node_words (
                .clk(clk), .rst(core_rst), .inval_i(mem_we),
                .word_req_valid_i(node_req_valid), .word_req_ready_o(node_req_ready),
                .word_req_addr_i(node_req_addr),
                .word_resp_valid_o(node_resp_valid), .word_resp_data_o(node_resp_data),
                .hdr_i(nr_hdr),
                .req_valid_o(nr_valid), .req_ready_i(nr_ready), .req_index_o(nr_index),
                .req_tag_o(nr_tag), .resp_valid_i(nr_rvalid), .resp_ready_o(nr_rready),
                .resp_data_i(nr_data), .resp_tag_i(nr_rtag)
            );
            rt_rec_words #(.REC_WORDS(TRI_WORDS), .HDR_WORDS(0), .AW(TRI_AW),
                           .IDX_W(TIW), .TAG_W(1)) u_tri_words (
                .clk(clk), .rst(core_rst), .inval_i(mem_we),
                .word_req_valid_i(tri_req_valid), .word_req_ready_o(tri_req_ready),
                .word_req_addr_i(tri_req_addr),
                .word_resp_valid_o(tri_resp_valid), .word_resp_data_o(tri_resp_data),
                .hdr_i(32'd0),
                .req_valid_o(tr_valid), .req_ready_i(tr_ready), .req_index_o(tr_index),
                .req_tag_o(tr_tag), .resp_valid_i(tr_rvalid), .resp_ready_o(tr_rready),
                .resp_data_i(tr_data), .resp_tag_i(tr_rtag)
            );
            rt_scene_sdram #(
                .CLOCK_HZ(CLOCK_HZ), .NODE_REC_W(NODE_REC_W), .NODE_HDR_W(NODE_HDR_W),
                .NODE_CAP(NODE_REC_CAP), .TRI_REC_W(TRI_WORDS), .TRI_CAP(TRI_CAP),
                .NODE_AW(NODE_AW), .TRI_AW(TRI_UAW), .NODE_IDX_W(NIW), .TRI_IDX_W(TIW),
                .VTX_CAP(VTX_CAP), .VTX_AW(VTX_AW), .VTX_IDX_W(VTX_IW), .VTX_LINES(SD_VTX_LINES),
                .TAG_W(1), .NODE_LINES(SD_NODE_LINES), .TRI_LINES(SD_TRI_LINES),
                .NODE_PIN(SD_NODE_PIN), .TRI_PIN(SD_TRI_PIN), .MISSES(SD_MISSES),
                .COL_W(SD_COL_W), .RD_DELAY(SD_RD_DELAY), .T_INIT_NS(SD_T_INIT_NS)
            ) u_scene (
                .clk(clk), .rst(rst), .flush_i(fe_abort),
                .we_i(mem_we), .sel_i(mem_sel), .vtx_i(mem_vtx), .waddr_i(mem_addr),
                .wdata_i(mem_wdata),
                .mrd_i(fe_mrd), .mrd_ready_o(sd_mrdy), .rdata_o(sd_rdata),
                .wr_overflow_o(sd_ovf),
                .node_req_valid_i(nr_valid), .node_req_ready_o(nr_ready),
                .node_req_index_i(nr_index), .node_req_tag_i(nr_tag),
                .node_resp_valid_o(nr_rvalid), .node_resp_ready_i(nr_rready),
                .node_resp_data_o(nr_data), .node_resp_tag_o(nr_rtag), .hdr_o(nr_hdr),
                .tri_req_valid_i(tr_valid), .tri_req_ready_o(tr_ready),
                .tri_req_index_i(tr_index), .tri_req_tag_i(tr_tag),
                .tri_resp_valid_o(tr_rvalid), .tri_resp_ready_i(tr_rready),
                .tri_resp_data_o(tr_data), .tri_resp_tag_o(tr_rtag),
                .hit_o(sd_hit), .miss_o(sd_miss), .busy_o(mem_busy),
                .sdram_cmd_o(sdram_cmd_o), .sdram_dq_o(sdram_dq_o),
                .sdram_dq_oe_o(sdram_dq_oe_o), .sdram_dq_i(sdram_dq_i)
            );
            assign node_crc_data = sd_rdata;
            assign tri_crc_data  = sd_rdata;
            assign mem_rd_ok     = !fe_mrd || sd_mrdy;
            assign mem_cache     = {sd_miss[1], sd_hit[1], sd_miss[0], sd_hit[0]};
            // verilator lint_off UNUSEDSIGNAL
            wire unused_sd = &{1'b0, sd_ovf};
            // verilator lint_on UNUSEDSIGNAL
        end else if (MEM_STYLE == 1) begin : g_spram
            scene_ram #(.WORDS(NODE_WORDS_ALL), .AW(NODE_AW), .SPRAM(1)) u_node_ram (
                .clk(clk), .rst(core_rst), .rd_waddr_i(fe_mrd),
                .we_i(mem_we && !mem_sel), .waddr_i(mem_addr[NODE_AW-1:0]), .wdata_i(mem_wdata),
                .req_valid_i(node_req_valid), .req_ready_o(node_req_ready),
                .req_addr_i(node_req_addr),
                .resp_valid_o(node_resp_valid), .resp_data_o(node_resp_data)
            );
            scene_ram #(.WORDS(TRI_WORDS_ALL), .AW(TRI_AW), .SPRAM(1)) u_tri_ram (
                .clk(clk), .rst(core_rst), .rd_waddr_i(fe_mrd),
                .we_i(mem_we && mem_sel), .waddr_i(mem_addr[TRI_AW-1:0]), .wdata_i(mem_wdata),
                .req_valid_i(tri_req_valid), .req_ready_o(tri_req_ready),
                .req_addr_i(tri_req_addr),
                .resp_valid_o(tri_resp_valid), .resp_data_o(tri_resp_data)
            );
        end else begin : g_infer
            scene_ram #(.WORDS(NODE_WORDS_ALL), .AW(NODE_AW)) u_node_ram (
                .clk(clk), .rst(core_rst), .rd_waddr_i(fe_mrd),
                .we_i(mem_we && !mem_sel), .waddr_i(mem_addr[NODE_AW-1:0]), .wdata_i(mem_wdata),
                .req_valid_i(node_req_valid), .req_ready_o(node_req_ready), .req_addr_i(node_req_addr),
                .resp_valid_o(node_resp_valid), .resp_data_o(node_resp_data)
            );
            scene_ram #(.WORDS(TRI_WORDS_ALL), .AW(TRI_AW)) u_tri_ram (
                .clk(clk), .rst(core_rst), .rd_waddr_i(fe_mrd),
                .we_i(mem_we && mem_sel), .waddr_i(mem_addr[TRI_AW-1:0]), .wdata_i(mem_wdata),
                .req_valid_i(tm_req_valid), .req_ready_o(tm_req_ready), .req_addr_i(tm_req_addr),
                .resp_valid_o(tm_resp_valid), .resp_data_o(tri_resp_data)
            );
        end
    endgenerate

    // ------------------------------------------------------------------ frame unit
    // the triangle memory's read port (CORE 0, MEM_STYLE 0): the core's requests, and the
    // frame unit's when the core has none; a response goes to whoever asked (a cycle later).
    // CORE 1: the frame unit's word requests go to rt_rec_bram's word read port (tw_*).
    wire              tm_req_valid, tm_req_ready, tm_resp_valid;
    wire [TRI_AW-1:0] tm_req_addr;
    wire              fr_trq_valid, fr_trq_ready, fr_trs_valid;
    wire [TRI_AW-1:0] fr_trq_addr;
    wire [31:0]       fr_trs_data;
    generate
        if (FRAME_UNIT != 0) begin : g_frame
            localparam integer TIW = FR_TIW;
            reg  sel_q, last_fr_q;      // the core's ray source (1: frame unit), held while
                                        // rt_core traces; the last ray's source
            if (CORE == 0) begin : g_tm_share
                reg  own_q;             // the response in flight is the frame unit's
                wire fr_grant = fr_trq_valid && !tri_req_valid;
                assign tm_req_valid   = tri_req_valid || fr_trq_valid;
                assign tm_req_addr    = tri_req_valid ? tri_req_addr : fr_trq_addr;
                assign tri_req_ready  = tm_req_ready;
                assign fr_trq_ready   = tm_req_ready && !tri_req_valid;
                assign tri_resp_valid = tm_resp_valid && !own_q;
                assign fr_trs_valid   = tm_resp_valid && own_q;
                assign fr_trs_data    = tri_resp_data;
                always @(posedge clk) begin
                    if (core_rst)
                        own_q <= 1'b0;
                    else if (tm_req_valid && tm_req_ready)
                        own_q <= fr_grant;
                end
                // verilator lint_off UNUSEDSIGNAL
                wire unused_tw = &{1'b0, tw_ready, tw_valid, tw_data};
                // verilator lint_on UNUSEDSIGNAL
            end else begin : g_tm_word
                assign tm_req_valid   = 1'b0;
                assign tm_req_addr    = {TRI_AW{1'b0}};
                assign tm_req_ready   = 1'b0;
                assign tm_resp_valid  = 1'b0;
                assign fr_trq_ready   = tw_ready;
                assign fr_trs_valid   = tw_valid;
                assign fr_trs_data    = tw_data;
                // verilator lint_off UNUSEDSIGNAL
                wire unused_tm = &{1'b0, tm_req_valid, tm_req_addr, tm_req_ready,
                                   tm_resp_valid};
                // verilator lint_on UNUSEDSIGNAL
            end
            // rays: between rays the host's and the unit's alternate; rt_core reads the ray
            // in place while busy (the choice is held), rt_core_mt copies it when it takes it
            wire host_v   = rq_valid && !fe_mrd;
            wire fr_v     = fr_ray_valid && !fe_mrd;
            wire pick_fr  = fr_v && (!host_v || !last_fr_q);
            wire hold     = (CORE == 0) && core_busy;
            wire sel      = hold ? sel_q : pick_fr;
            assign core_ray_valid = sel ? fr_v : host_v;
            assign core_ray_data  = sel ? fr_ray_data : rq_data;
            assign rq_ready       = core_ray_ready && !fe_mrd && !sel;
            assign fr_ray_ready   = core_ray_ready && !fe_mrd && sel;
            // results: id bit FRAME_ID_BIT set -> the frame unit
            wire to_fr = core_hit_data[8*HIT_OFF_ID + FRAME_ID_BIT];
            assign fr_hit_valid   = core_hit_valid && to_fr;
            assign hq_in_valid    = core_hit_valid && !to_fr;
            assign core_hit_ready = to_fr ? fr_hit_ready : hq_in_ready;
            always @(posedge clk) begin
                if (core_rst) begin
                    sel_q     <= 1'b0;
                    last_fr_q <= 1'b0;
                end else begin
                    sel_q <= sel;
                    if (core_ray_valid && core_ray_ready)
                        last_fr_q <= sel;
                end
            end
            rt_frame #(
                .EXP_W(EXP_W), .MAN_W(MAN_W), .INTERSECTOR(INTERSECTOR), .N_PATH(FRAME_PATHS),
                .TRI_CAP(TRI_CAP), .TRI_AW(TRI_AW), .TIW(TIW),
                .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES)
            ) u_frame (
                .clk(clk), .rst(core_rst),
                .go_i(fr_go), .cfg_i(fr_cfg), .row_limit_i(fr_row_limit),
                .tbl_we_i(fr_tbl_we), .tbl_i(fr_mem_tbl), .tbl_addr_i(mem_addr),
                .tbl_wdata_i(mem_wdata), .mrd_i(fe_mrd), .tbl_rdata_o(fr_tbl_rdata),
                .ray_valid_o(fr_ray_valid), .ray_ready_i(fr_ray_ready), .ray_data_o(fr_ray_data),
                .hit_valid_i(fr_hit_valid), .hit_ready_o(fr_hit_ready),
                .hit_data_i(core_hit_data), .hit_rec_i(core_hit_rec[TIW-1:0]),
                .trq_valid_o(fr_trq_valid), .trq_ready_i(fr_trq_ready), .trq_addr_o(fr_trq_addr),
                .trs_valid_i(fr_trs_valid), .trs_data_i(fr_trs_data),
                .pix_valid_o(fr_pix_valid), .pix_ready_i(fr_pix_ready), .pix_x_o(fr_pix_x),
                .pix_y_o(fr_pix_y), .pix_rgb_o(fr_pix_rgb),
                .fray_primary_o(fr_prim), .fray_shadow_o(fr_shadow), .busy_o(fr_busy)
            );
            // verilator lint_off UNUSEDSIGNAL
            wire unused_fr = &{1'b0, fr_active, core_hit_rec};
            // verilator lint_on UNUSEDSIGNAL
        end else begin : g_no_frame
            if (CORE == 0 && MEM_STYLE == 0) begin : g_tm    // (g_infer's port)
                assign tm_req_valid   = tri_req_valid;
                assign tm_req_addr    = tri_req_addr;
                assign tri_req_ready  = tm_req_ready;
                assign tri_resp_valid = tm_resp_valid;
            end else begin : g_no_tm                          // (the memories' own ports)
                assign tm_req_valid   = 1'b0;
                assign tm_req_addr    = {TRI_AW{1'b0}};
                assign tm_req_ready   = 1'b0;
                assign tm_resp_valid  = 1'b0;
                // verilator lint_off UNUSEDSIGNAL
                wire unused_tm = &{1'b0, tm_req_valid, tm_req_addr, tm_req_ready, tm_resp_valid};
                // verilator lint_on UNUSEDSIGNAL
            end
            assign core_ray_valid = rq_valid && !fe_mrd;
            assign core_ray_data  = rq_data;
            assign rq_ready       = core_ray_ready && !fe_mrd;
            assign hq_in_valid    = core_hit_valid;
            assign core_hit_ready = hq_in_ready;
            assign fr_ray_valid   = 1'b0;
            assign fr_ray_data    = {`RT_RAY_W{1'b0}};
            assign fr_ray_ready   = 1'b0;
            assign fr_hit_valid   = 1'b0;
            assign fr_hit_ready   = 1'b0;
            assign fr_trq_valid   = 1'b0;
            assign fr_trq_ready   = 1'b0;
            assign fr_trs_valid   = 1'b0;
            assign fr_trs_data    = 32'd0;
            assign fr_trq_addr    = {TRI_AW{1'b0}};
            assign fr_pix_valid   = 1'b0;
            assign fr_pix_x       = 16'd0;
            assign fr_pix_y       = 16'd0;
            assign fr_pix_rgb     = 24'd0;
            assign fr_prim        = 1'b0;
            assign fr_shadow      = 1'b0;
            assign fr_busy        = 1'b0;
            assign fr_tbl_rdata   = 32'd0;
            // verilator lint_off UNUSEDSIGNAL
            wire unused_nofr = &{1'b0, fr_go, fr_cfg, fr_active, fr_row_limit, fr_pix_ready,
                                 fr_tbl_we, fr_mem_tbl, fr_ray_valid, fr_ray_data, fr_ray_ready,
                                 fr_hit_valid, fr_hit_ready, fr_trq_valid, fr_trq_addr,
                                 fr_trq_ready, fr_trs_valid, fr_trs_data, core_hit_rec,
                                 tw_ready, tw_valid, tw_data};
            // verilator lint_on UNUSEDSIGNAL
        end
    endgenerate

    // ------------------------------------------------------------------ status
    // verilator lint_off UNUSEDSIGNAL
    wire unused_addr_bits = &{1'b0, mem_addr[31:NODE_AW], mem_addr[31:TRI_AW], mem_vtx};
    // verilator lint_on UNUSEDSIGNAL
    assign idle_o = fe_idle && rq_empty && (hq_count == {HQ_CW{1'b0}})
                    && !core_busy && !mem_busy && !fr_busy;

    reg [23:0] beat_q;
    always @(posedge clk) begin
        if (rst) beat_q <= 24'd0;
        else     beat_q <= beat_q + 24'd1;
    end
    assign led_o = {beat_q[23], rx_overflow, !fe_idle, core_busy};
endmodule
`default_nettype wire
