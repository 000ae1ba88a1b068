`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// cmd_exec: executes the frames presented by frame_rx.
//
// Takes one presented frame at a time (frame_valid_i), reads its payload through the frame
// buffer read port (one byte every two cycles; address in one cycle, data the next), acts on
// it and acknowledges it with frame_ready_o (one cycle) as soon as it no longer needs the
// buffer; then it sends the response, if any, as one byte stream on rsp_* holding the frame
// body cmd, seq_q, len (u16 LE), payload (rsp_last_o on its final byte; frame_tx adds the sync
// byte and the CRC). Nothing is acted on unless the frame's CRC matched.
//
// Problems with the frame itself (TOO_LONG, BAD_CRC, BAD_LENGTH, UNKNOWN_CMD) are answered
// with an ERROR frame; the outcome of a well-formed WRITE or SCENE is the status byte of its
// own answer (OK, OUT_OF_RANGE, TOO_BIG), as rtunit.fakedev models it.
//   too long         -> ERROR (0xFF) [TOO_LONG]
//   bad CRC          -> ERROR [BAD_CRC]                         (nothing else happens)
//   INFO   (LEN 0)   -> INFO|0x80 with the INFO record built from the parameters
//   WRITE  mem u8, addr u32, words u32...: (LEN-5) must be a positive multiple of 4
//                       (else ERROR [BAD_LENGTH]); mem must be NODE/TRI (or VTX if VTX_CAP >
//                       0) and addr..addr+n-1 must lie inside NODE_CAP*NODE_REC_W+NODE_HDR_W /
//                       TRI_CAP*TRI_REC_W / VTX_CAP*VTX_WORDS words (else
//                       WRITE|0x80 [OUT_OF_RANGE]); only then are the words written, one
//                       mem_we_o pulse per word, then WRITE|0x80 [OK]
//   SCENE  nodes u32, tris u32, vtx u32 (LEN SCENE_BYTES, else ERROR [BAD_LENGTH]) ->
//                       SCENE|0x80 [OK] or [TOO_BIG] (nodes > NODE_CAP, tris > TRI_CAP or
//                       vtx > VTX_CAP)
//   RAYS   k*37 bytes, k >= 1 (else ERROR [BAD_LENGTH]): each record is unpacked into the
//                       ray word, RT_RAY_W bits (record byte i = word bits 8i+7..8i), and
//                       pushed on the ray stream (waiting for ray_ready_i); no response on success
//   STATS  clear u8 (LEN 1, else ERROR [BAD_LENGTH]) -> STATS|0x80 with a snapshot of stats_i
//                       taken in one cycle; stats_clear_o pulses in that same cycle if clear
//   ABORT  (LEN 0)   -> waits until frame_tx is between frames (tx_idle_i), pulses abort_o for
//                       one cycle (the top resets the core, the ray and hit queues, the scene
//                       memories' read side and frame_tx with it), then ABORT|0x80 [OK]
//   MEMCRC mem u8, addr u32, end u32 (LEN 9) -> claims the scene memories' read side
//                       (mrd_o), waits for core_idle_i, then reads words addr..end-1 of memory
//                       mem (mem_rdata_i, one cycle after the address on mem_addr_o) and
//                       answers MEMCRC|0x80 [OK, crc u32] with the frame CRC (CRC-32) of their bytes (LE),
//                       or [OUT_OF_RANGE, x] for a bad mem or a word past the memory's end
//   other cmd        -> ERROR [UNKNOWN_CMD]
// With FRAME_UNIT = 1 (the frame unit, docs/frame.md; with 0 all of this is absent and the
// three commands are UNKNOWN_CMD, the tables OUT_OF_RANGE, exactly as before):
//   WRITE / MEMCRC also take the tables MEM_MAT (FRAME_MAX_MATERIALS*MAT_WORDS words),
//                       MEM_LIGHT (FRAME_MAX_LIGHTS*LIGHT_WORDS) and MEM_TMAT ((TRI_CAP+3)/4):
//                       written with tbl_we_o pulses (mem_tbl_o names the table, mem_we_o
//                       stays low), read for MEMCRC from tbl_rdata_i (a cycle after
//                       mem_addr_o, like the scene memories)
//   FRAME  frame_req, camera (LEN FRAME_REQ_BYTES+CAMERA_BYTES, else ERROR [BAD_LENGTH]):
//                       a first pass over the payload checks width (1..FRAME_MAX_WIDTH),
//                       height (1..FRAME_MAX_HEIGHT), spp (1..FRAME_MAX_SPP), n_lights
//                       (<= FRAME_MAX_LIGHTS), n_materials (1..FRAME_MAX_MATERIALS): else
//                       ERROR [OUT_OF_RANGE] and nothing changes; then the payload is copied
//                       into frame_cfg_o (byte i = bits 8i+7..8i) and frame_go_o pulses (with
//                       frame_seq_o = the FRAME's seq); no answer of its own (the frame's
//                       LINE frames answer it). frame_cfg_o changes only during that copy.
//   LINE   ack u16, want u16 (LEN LINE_REQ_BYTES, else ERROR [BAD_LENGTH]): handed to the line
//                       buffer on lreq_* (valid/ready, seq on frame_seq_o), which answers it
//   FSTATS clear u8 (LEN 1, else ERROR [BAD_LENGTH]) -> FSTATS|0x80 with a snapshot of
//                       fstats_i; fstats_clear_o pulses in that cycle if clear
// Every response echoes the request's seq_q. INFO and STATS errors use ERROR frames because
// their normal response carries a record, not a status.
module cmd_exec #(
    parameter integer        MAX_PAYLOAD = 1024,      // must equal PROTO_MAX_PAYLOAD
    // INFO record contents (each is reported, not used, except the capacities)
    parameter integer        EXP_W       = 8,         // float exponent bits (1..255)
    parameter integer        MAN_W       = 23,        // float fraction bits (1..255)
    parameter integer        INTERSECTOR = 0,         // 0 = Moller-Trumbore
    parameter integer        STACK_DEPTH = 32,        // traversal stack entries (1..255)
    parameter integer        NODE_CAP    = 1024,      // node records that fit (1..2^24)
    parameter integer        NODE_REC_W  = 14,        // words per node record (NODE_WORDS,
                                                      // or QNODE_WORDS for quantized boxes)
    parameter integer        NODE_HDR_W  = 0,         // header words before the records
    parameter integer        TRI_CAP     = 1024,      // triangle records that fit (1..2^24)
    parameter integer        TRI_REC_W   = 13,        // words per triangle-memory record:
                                                      // TRI_WORDS, or TRI_IWORDS when indexed
    parameter integer        VTX_CAP     = 0,         // vertices the vertex memory holds (0:
                                                      // none, record layout; else indexed)
    parameter integer        CLOCK_HZ    = 12000000,  // core clock, Hz
    parameter integer        BAUD        = 3000000,   // UART baud rate
    parameter integer        RAY_QUEUE   = 32,        // ray credits (1..65535)
    parameter integer        HIT_QUEUE   = 32,        // hit queue entries (1..65535)
    parameter [127:0]        NAME        = "fp32-mt", // configuration name, <= 16 ASCII chars
    parameter integer        MEMCRC      = 1,         // 1: MEMCRC command; 0: UNKNOWN_CMD
    parameter integer        FRAME_UNIT  = 0          // 1: FRAME, LINE, FSTATS and the tables
) (
    input  wire                           clk,
    input  wire                           rst,            // synchronous, active high
    // presented frame (from frame_rx)
    input  wire                           frame_valid_i,
    output wire                           frame_ready_o,  // done with frame and buffer
    input  wire [7:0]                     frame_cmd_i,
    input  wire [7:0]                     frame_seq_i,
    input  wire [15:0]                    frame_len_i,
    input  wire                           frame_crc_ok_i,
    input  wire                           frame_too_long_i,
    // frame buffer read port (data one cycle after the address)
    output wire [$clog2(MAX_PAYLOAD)-1:0] buf_rd_addr_o,
    input  wire [7:0]                     buf_rd_data_i,
    // response frame body (to frame_tx): cmd, seq_q, len_q lo, len_q hi, payload
    output wire                           rsp_valid_o,
    input  wire                           rsp_ready_i,
    output reg  [7:0]                     rsp_data_o,
    output wire                           rsp_last_o,
    // ray stream
    output wire                           ray_valid_o,
    input  wire                           ray_ready_i,
    output wire [`RT_RAY_W-1:0]           ray_data_o,
    // scene memory write port (word address, already range-checked)
    output wire                           mem_we_o,
    output wire                           mem_sel_o,      // 0 node memory, 1 triangle or
                                                          // vertex memory
    output wire                           mem_vtx_o,      // the vertex memory (VTX_CAP > 0)
    output wire [31:0]                    mem_addr_o,
    output wire [31:0]                    mem_wdata_o,    // valid with mem_we_o
    // statistics: the STATS record as laid out on the wire (byte i = bits 8i+7..8i)
    input  wire [STATS_BYTES*8-1:0]       stats_i,
    output wire                           stats_clear_o,
    // ABORT: soft reset of the ray path, a one-cycle pulse while tx_idle_i is high
    input  wire                           tx_idle_i,      // frame_tx is between frames
    output wire                           abort_o,
    // MEMCRC: scene memory read side (the top reads both memories at mem_addr_o)
    output wire                           mrd_o,          // read at mem_addr_o, core held off
    input  wire                           core_idle_i,    // no ray in the core
    input  wire [31:0]                    node_rdata_i,   // word at mem_addr_o, a cycle later
    input  wire [31:0]                    tri_rdata_i,    // (the vertex memory's with mem_vtx_o)
    // frame unit (FRAME_UNIT = 1; otherwise outputs constant 0 and inputs unused)
    output wire                           frame_go_o,     // pulse: FRAME accepted, cfg valid
    output wire [8*(FRAME_REQ_BYTES+CAMERA_BYTES)-1:0] frame_cfg_o,  // frame_req, camera
    output wire [7:0]                     frame_seq_o,    // seq of the FRAME / LINE request
    output wire                           lreq_valid_o,   // LINE request to the line buffer
    input  wire                           lreq_ready_i,
    output wire [15:0]                    lreq_ack_o,
    output wire [15:0]                    lreq_want_o,
    input  wire [8*FRAME_STATS_BYTES-1:0] fstats_i,       // FSTATS record as on the wire
    output wire                           fstats_clear_o,
    output wire                           tbl_we_o,       // table word write at mem_addr_o
    output wire [1:0]                     mem_tbl_o,      // 0 scene memories, 1 MAT, 2 LIGHT,
                                                          // 3 TMAT (with tbl_we_o and mrd_o)
    input  wire [31:0]                    tbl_rdata_i,    // table word at mem_addr_o, a cycle
                                                          // later (MEMCRC)
    // status
    output wire                           busy_o          // a frame or response in progress
);

    // verilator lint_off UNUSEDPARAM
    // (the shared protocol header defines every protocol constant; each module uses a few)
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
    // verilator lint_on UNUSEDPARAM

    // registered outputs
    reg        mem_we_q;
    reg        mem_sel_q;
    reg        mem_vtx_q;
    reg [31:0] mem_addr_q;
    reg        stats_clear_q;
    assign mem_we_o      = mem_we_q;
    assign mem_sel_o     = mem_sel_q;
    assign mem_vtx_o     = mem_vtx_q;
    assign mem_addr_o    = mem_addr_q;
    assign stats_clear_o = stats_clear_q;
    reg        tbl_we_q;
    reg [1:0]  mem_tbl_q;
    reg        fstats_clear_q;
    reg        frame_go_q;
    reg [8*(FRAME_REQ_BYTES+CAMERA_BYTES)-1:0] fcfg_q;
    assign tbl_we_o       = tbl_we_q;
    assign mem_tbl_o      = mem_tbl_q;
    assign fstats_clear_o = fstats_clear_q;
    assign frame_go_o     = frame_go_q;
    localparam integer FU = (FRAME_UNIT != 0) ? 1 : 0;

    localparam integer AW = $clog2(MAX_PAYLOAD);
    // LEN, payload index and the RAYS remainder need only AW+1 bits: the payload is read
    // only from frames with a good CRC, and frame_rx never gives those LEN > MAX_PAYLOAD.
    localparam integer LW = AW + 1;

    // ---- elaboration-time parameter checks ----
    generate
        if (MAX_PAYLOAD != PROTO_MAX_PAYLOAD) begin : g_bad_max
            rtunit_param_error_cmd_exec_max_payload u_err ();
        end
        if (STATS_BYTES > 63) begin : g_bad_rec
            rtunit_param_error_cmd_exec_record_sizes u_err ();
        end
        if (EXP_W < 1 || EXP_W > 255 || MAN_W < 1 || MAN_W > 255) begin : g_bad_fmt
            rtunit_param_error_cmd_exec_float_format u_err ();
        end
        if (INTERSECTOR < 0 || INTERSECTOR > 255 || STACK_DEPTH < 1 || STACK_DEPTH > 255) begin : g_bad_core
            rtunit_param_error_cmd_exec_core_params u_err ();
        end
        if (NODE_CAP < 1 || NODE_CAP > (1 << 24) || TRI_CAP < 1 || TRI_CAP > (1 << 24) ||
            VTX_CAP < 0 || VTX_CAP > (1 << VTX_INDEX_BITS) ||
            TRI_REC_W != ((VTX_CAP > 0) ? TRI_IWORDS : TRI_WORDS)) begin : g_bad_cap
            rtunit_param_error_cmd_exec_capacity u_err ();
        end
        if (RAY_QUEUE < 1 || RAY_QUEUE > 65535 || HIT_QUEUE < 1 || HIT_QUEUE > 65535) begin : g_bad_q
            rtunit_param_error_cmd_exec_queue u_err ();
        end
        if (CLOCK_HZ < 1 || BAUD < 1) begin : g_bad_clk
            rtunit_param_error_cmd_exec_clock u_err ();
        end
        if (FRAME_UNIT < 0 || FRAME_UNIT > 1 ||
            (FU != 0 && (FRAME_STATS_BYTES > STATS_BYTES || LINE_REQ_OFF_ACK != 0 ||
                         LINE_REQ_OFF_WANT != 2 || LINE_REQ_BYTES != 4 ||
                         FRAME_REQ_BYTES + CAMERA_BYTES > 127))) begin : g_bad_frame
            rtunit_param_error_cmd_exec_frame_unit u_err ();
        end
    endgenerate

    // ---- INFO record (constant) ----
    // NAME arrives right-justified (Verilog string in a 128-bit vector); find its length and
    // place its characters in string order, zero padded.
    function integer name_len;
        input [127:0] s;
        integer k;
        begin
            name_len = 0;
            for (k = 0; k < 16; k = k + 1)
                if (s[8*k +: 8] != 8'h00)
                    name_len = k + 1;
        end
    endfunction
    localparam integer NAME_LEN = name_len(NAME);

    localparam [31:0] P_VERSION_32 = PROTO_VERSION;
    localparam [15:0] P_VERSION = P_VERSION_32[15:0];
    localparam [31:0] P_EXP_W_32 = EXP_W;
    localparam [7:0] P_EXP_W = P_EXP_W_32[7:0];
    localparam [31:0] P_MAN_W_32 = MAN_W;
    localparam [7:0] P_MAN_W = P_MAN_W_32[7:0];
    localparam [31:0] P_ISECT_32 = INTERSECTOR;
    localparam [7:0] P_ISECT = P_ISECT_32[7:0];
    localparam [31:0] P_STACK_32 = STACK_DEPTH;
    localparam [7:0] P_STACK = P_STACK_32[7:0];
    localparam [31:0] P_NODES   = NODE_CAP;
    localparam [31:0] P_TRIS    = TRI_CAP;
    localparam [31:0] P_VTX     = VTX_CAP;
    localparam [7:0]  P_TLAYOUT = (VTX_CAP > 0) ? TRI_LAYOUT_INDEXED : TRI_LAYOUT_RECORDS;
    localparam [31:0] P_CLOCK   = CLOCK_HZ;
    localparam [31:0] P_BAUD    = BAUD;
    localparam [31:0] P_RQ_32 = RAY_QUEUE;
    localparam [15:0] P_RQ = P_RQ_32[15:0];
    localparam [31:0] P_HQ_32 = HIT_QUEUE;
    localparam [15:0] P_HQ = P_HQ_32[15:0];
    localparam [31:0] P_MAXP_32 = PROTO_MAX_PAYLOAD;
    localparam [15:0] P_MAXP = P_MAXP_32[15:0];

    wire [8*INFO_BYTES-1:0] info_rec;
    assign info_rec[8*INFO_OFF_VERSION       +: 16] = P_VERSION;
    assign info_rec[8*INFO_OFF_EXP_W         +: 8]  = P_EXP_W;
    assign info_rec[8*INFO_OFF_MAN_W         +: 8]  = P_MAN_W;
    assign info_rec[8*INFO_OFF_INTERSECTOR   +: 8]  = P_ISECT;
    assign info_rec[8*INFO_OFF_STACK_DEPTH   +: 8]  = P_STACK;
    assign info_rec[8*INFO_OFF_NODE_CAPACITY +: 32] = P_NODES;
    assign info_rec[8*INFO_OFF_TRI_CAPACITY  +: 32] = P_TRIS;
    assign info_rec[8*INFO_OFF_CLOCK_HZ      +: 32] = P_CLOCK;
    assign info_rec[8*INFO_OFF_BAUD          +: 32] = P_BAUD;
    assign info_rec[8*INFO_OFF_RAY_QUEUE     +: 16] = P_RQ;
    assign info_rec[8*INFO_OFF_HIT_QUEUE     +: 16] = P_HQ;
    assign info_rec[8*INFO_OFF_MAX_PAYLOAD   +: 16] = P_MAXP;
    assign info_rec[8*INFO_OFF_VTX_CAPACITY  +: 32] = P_VTX;
    assign info_rec[8*INFO_OFF_TRI_LAYOUT    +: 8]  = P_TLAYOUT;
    genvar gj;
    generate
        for (gj = 0; gj < 16; gj = gj + 1) begin : g_name
            if (gj < NAME_LEN) begin : g_chr
                assign info_rec[8*(INFO_OFF_NAME + gj) +: 8] = NAME[8*(NAME_LEN - 1 - gj) +: 8];
            end else begin : g_pad
                assign info_rec[8*(INFO_OFF_NAME + gj) +: 8] = 8'h00;
            end
        end
    endgenerate

    // capacities in words, 33 bits so that addr + count cannot wrap
    localparam [32:0] NODE_WORDS_CAP = NODE_CAP * NODE_REC_W + NODE_HDR_W;
    localparam [32:0] TRI_WORDS_CAP  = TRI_CAP * TRI_REC_W;
    // (1 without a vertex memory: never used then, and not a constant comparison)
    localparam [32:0] VTX_WORDS_CAP  = (VTX_CAP > 0) ? VTX_CAP * VTX_WORDS : 1;
    localparam integer NT_WORDS      = (NODE_CAP * NODE_REC_W + NODE_HDR_W > TRI_CAP * TRI_REC_W)
                                       ? NODE_CAP * NODE_REC_W + NODE_HDR_W : TRI_CAP * TRI_REC_W;
    localparam integer NTV_WORDS     = (VTX_CAP * VTX_WORDS > NT_WORDS) ? VTX_CAP * VTX_WORDS
                                                                        : NT_WORDS;
    // the frame unit's tables (only with FU: else no word of them exists)
    localparam integer MAT_WCAP      = FRAME_MAX_MATERIALS * MAT_WORDS;
    localparam integer LIGHT_WCAP    = FRAME_MAX_LIGHTS * LIGHT_WORDS;
    localparam integer TMAT_WCAP     = (TRI_CAP + 3) / 4;
    localparam integer TBL_WORDS0    = (MAT_WCAP > LIGHT_WCAP) ? MAT_WCAP : LIGHT_WCAP;
    localparam integer TBL_WORDS     = (FU == 0) ? 0 :
                                       (TBL_WORDS0 > TMAT_WCAP) ? TBL_WORDS0 : TMAT_WCAP;
    localparam integer MAX_WORDS     = (TBL_WORDS > NTV_WORDS) ? TBL_WORDS : NTV_WORDS;
    localparam [31:0] MAT_WCAP32     = MAT_WCAP;
    localparam [31:0] LIGHT_WCAP32   = LIGHT_WCAP;
    localparam [31:0] TMAT_WCAP32    = TMAT_WCAP;
    localparam [32:0] MAT_WORDS_CAP  = {1'b0, MAT_WCAP32};
    localparam [32:0] LIGHT_WORDS_CAP = {1'b0, LIGHT_WCAP32};
    localparam [32:0] TMAT_WORDS_CAP = {1'b0, TMAT_WCAP32};
    localparam [31:0] FCFG_LEN32     = FRAME_REQ_BYTES + CAMERA_BYTES;
    localparam [15:0] FCFG_LEN       = FCFG_LEN32[15:0];
    localparam [31:0] LREQ_LEN32     = LINE_REQ_BYTES;
    localparam [15:0] LREQ_LEN       = LREQ_LEN32[15:0];
    localparam [31:0] FSTATS_LEN32   = FRAME_STATS_BYTES;
    localparam [15:0] FSTATS_LEN     = FSTATS_LEN32[15:0];
    // FRAME check pass: the last byte of each checked field
    localparam integer FC_W   = FRAME_REQ_OFF_WIDTH + 1;
    localparam integer FC_H   = FRAME_REQ_OFF_HEIGHT + 1;
    localparam integer FC_SPP = FRAME_REQ_OFF_SPP + 1;
    localparam integer FC_NL  = FRAME_REQ_OFF_N_LIGHTS;
    localparam integer FC_NM  = FRAME_REQ_OFF_N_MATERIALS + 1;
    localparam integer FC_L0  = (FC_W > FC_H) ? FC_W : FC_H;
    localparam integer FC_L1  = (FC_L0 > FC_SPP) ? FC_L0 : FC_SPP;
    localparam integer FC_L2  = (FC_L1 > FC_NL) ? FC_L1 : FC_NL;
    localparam integer FC_LAST = (FC_L2 > FC_NM) ? FC_L2 : FC_NM;
    localparam [31:0] FC_W32 = FC_W, FC_H32 = FC_H, FC_SPP32 = FC_SPP, FC_NL32 = FC_NL,
                      FC_NM32 = FC_NM, FC_LAST32 = FC_LAST;
    localparam [31:0] FMAX_W32   = FRAME_MAX_WIDTH;
    localparam [31:0] FMAX_H32   = FRAME_MAX_HEIGHT;
    localparam [31:0] FMAX_SPP32 = FRAME_MAX_SPP;
    localparam [31:0] FMAX_NL32  = FRAME_MAX_LIGHTS;
    localparam [31:0] FMAX_NM32  = FRAME_MAX_MATERIALS;
    localparam integer CAPB          = $clog2(MAX_WORDS + 1);   // bits of the larger capacity
    localparam integer EW            = ((CAPB > LW) ? CAPB : LW) + 1;
    localparam [31:0] RAYB32         = RAY_BYTES;
    localparam [31:0] INFO_LEN32     = INFO_BYTES;
    localparam [31:0] STATS_LEN32    = STATS_BYTES;
    localparam [15:0] INFO_LEN       = INFO_LEN32[15:0];
    localparam [15:0] STATS_LEN      = STATS_LEN32[15:0];
    localparam [15:0] RAYB           = RAYB32[15:0];
    localparam [31:0] MEMCRC_LEN32   = MEMCRC_BYTES;
    localparam [15:0] MEMCRC_LEN     = MEMCRC_LEN32[15:0];
    localparam [31:0] MCANS_LEN32    = MEMCRC_ANS_BYTES;
    localparam [15:0] MCANS_LEN      = MCANS_LEN32[15:0];
    localparam integer MCW           = 8 * PROTO_CRC_BYTES;     // MEMCRC bits
    localparam [31:0] NODE_CAP_W     = NODE_CAP;
    localparam [31:0] TRI_CAP_W      = TRI_CAP;
    localparam [31:0] VTX_CAP_W      = VTX_CAP;
    localparam [31:0] SCENE_LEN32    = SCENE_BYTES;
    localparam [15:0] SCENE_LEN      = SCENE_LEN32[15:0];
    localparam [31:0] SC_NODES_END32 = SCENE_OFF_NODES + 3;   // last byte of each count
    localparam [31:0] SC_TRIS_END32  = SCENE_OFF_TRIS + 3;
    localparam [31:0] SC_VTX_END32   = SCENE_OFF_VTX + 3;
    localparam [LW-1:0] SC_NODES_END = SC_NODES_END32[LW-1:0];
    localparam [LW-1:0] SC_TRIS_END  = SC_TRIS_END32[LW-1:0];
    localparam [LW-1:0] SC_VTX_END   = SC_VTX_END32[LW-1:0];
    localparam [LW-1:0] SC_LAST      = SCENE_LEN32[LW-1:0] - 1'b1;

    // ---- state_q ----
    localparam [4:0] X_IDLE   = 5'd0,   // waiting for a frame
                     X_WHDR   = 5'd1,   // WRITE: reading mem and addr
                     X_WCHK   = 5'd2,   // WRITE: range check
                     X_WDATA  = 5'd3,   // WRITE: reading and writing words
                     X_SCENE  = 5'd4,   // SCENE: reading and checking counts
                     X_STATS  = 5'd5,   // STATS: reading the clear flag
                     X_RCHK   = 5'd6,   // RAYS: LEN divisible by 37?
                     X_RLOAD  = 5'd7,   // RAYS: reading one 37-byte record
                     X_RPUSH  = 5'd8,   // RAYS: pushing the ray word
                     X_REL    = 5'd9,   // acknowledging the frame
                     X_EMIT   = 5'd10,  // sending the response body
                     X_ABORT  = 5'd11,  // ABORT: waiting for frame_tx to be between frames
                     X_MEND   = 5'd12,  // MEMCRC: reading the end address
                     X_MWAIT  = 5'd13,  // MEMCRC: waiting for the core to be idle
                     X_MREAD  = 5'd14,  // MEMCRC: reading words, CRC over their bytes
                     X_FCHK   = 5'd15,  // FRAME: checking the sizes and counts (FRAME_UNIT)
                     X_FLOAD  = 5'd16,  // FRAME: copying the payload into frame_cfg_o
                     X_LINE   = 5'd17,  // LINE: reading ack and want
                     X_LPUSH  = 5'd18;  // LINE: handing the request to the line buffer

    localparam [1:0] K_STATUS = 2'd0,   // payload [status u8]
                     K_INFO   = 2'd1,   // payload INFO record
                     K_STATS  = 2'd2,   // payload STATS snapshot
                     K_CRC    = 2'd3;   // payload memcrc_ans [status u8, crc u32]

    reg [4:0]   state_q;
    reg [7:0]   seq_q;          // request seq (echoed)
    reg [LW-1:0] len_q;         // request LEN (good-CRC frames: <= MAX_PAYLOAD)
    reg [LW-1:0] rd_idx_q;      // next payload byte to read
    reg         rd_ph_q;        // 0: address presented, 1: buf_rd_data_i is byte rd_idx_q
    reg [31:0]  word_sr_q;      // little-endian word assembly
    reg [7:0]   wmem_q;         // WRITE mem byte
    reg         too_big_q;      // SCENE verdict
    reg [LW-1:0] rem_q;         // RAYS length check remainder
    reg [5:0]   rbyte_q;        // byte within the current ray record
    reg [`RT_RAY_W-1:0] ray_sr_q;       // ray word assembly (record byte i -> bits 8i+7..8i, written
                              // in place so that bits nobody reads synthesize away)
    reg [STATS_BYTES*8-1:0] snap_q;   // STATS snapshot
    reg         rsp_pend_q;     // a response follows the acknowledge
    reg [7:0]   rsp_cmd_q;
    reg [1:0]   rsp_kind_q;
    reg [7:0]   rsp_status_q;
    reg [5:0]   rsp_idx_q;      // byte of the response body being offered
    reg         is_crc_q;       // the WRITE header states serve a MEMCRC
    reg [MCW-1:0] mcrc_q;       // MEMCRC running CRC register
    reg         is_fst_q;       // the STATS states serve an FSTATS

    wire        byte_ok = rd_ph_q;                  // payload byte rd_idx_q on buf_rd_data_i
    wire [7:0]  b       = buf_rd_data_i;
    wire [31:0] word_in = {b, word_sr_q[31:8]};     // word completed by this byte
    wire        last_byte = (rd_idx_q == len_q - 1'b1);
    wire [LW-1:0] len_in  = frame_len_i[LW-1:0];

    assign buf_rd_addr_o = rd_idx_q[AW-1:0];
    assign frame_ready_o = (state_q == X_REL);
    assign ray_valid_o   = (state_q == X_RPUSH);
    assign ray_data_o    = ray_sr_q;
    assign mem_wdata_o   = word_sr_q;   // the word completed in the cycle before mem_we_o
    assign rsp_valid_o   = (state_q == X_EMIT);
    assign busy_o        = (state_q != X_IDLE);
    assign abort_o       = (state_q == X_ABORT) && tx_idle_i;
    assign frame_cfg_o   = fcfg_q;
    assign frame_seq_o   = seq_q;
    assign lreq_valid_o  = (FU != 0) && (state_q == X_LPUSH);
    assign lreq_ack_o    = word_sr_q[8*LINE_REQ_OFF_ACK +: 16];
    assign lreq_want_o   = word_sr_q[8*LINE_REQ_OFF_WANT +: 16];
    assign mrd_o         = (MEMCRC != 0) && ((state_q == X_MWAIT) || (state_q == X_MREAD));

    // MEMCRC: byte rbyte_q-1 (1..4) of the word read at mem_addr_o, CRC step over it
    wire [63:0] mwords   = {tri_rdata_i, node_rdata_i};
    wire [1:0]  mbyte    = rbyte_q[1:0] - 2'd1;
    wire [7:0]  mdata    = (mem_tbl_q != 2'd0) ? tbl_rdata_i[{mbyte, 3'b000} +: 8]
                                               : mwords[{mem_sel_o, mbyte, 3'b000} +: 8];
    wire [MCW-1:0] mcrc_next;
    // the answer record: status, then the CRC (final xor applied), as memcrc_ans lays it out
    wire [8*MEMCRC_ANS_BYTES-1:0] mcrc_rec = {mcrc_q ^ PROTO_CRC_XOROUT, rsp_status_q};
    generate
        if (MEMCRC_ANS_OFF_STATUS != 0 || MEMCRC_ANS_OFF_CRC != 1 ||
            MEMCRC_ANS_BYTES != 1 + PROTO_CRC_BYTES) begin : g_bad_mcans
            rtunit_param_error_cmd_exec_memcrc_ans u_err ();
        end
    endgenerate
    // words in the table mem_tbl_q names (MEMCRC)
    wire [32:0] tbl_wcap = (mem_tbl_q == 2'd1) ? MAT_WORDS_CAP :
                           (mem_tbl_q == 2'd2) ? LIGHT_WORDS_CAP : TMAT_WORDS_CAP;
    wire        mcrc_step = (MEMCRC != 0) && (state_q == X_MREAD) && (rbyte_q != 6'd0);
    wire        mdone     = (mem_addr_o == word_sr_q);
    wire        maddr_bad = |mem_addr_o[31:CAPB] ||
                            ((mem_tbl_q != 2'd0) ? ({1'b0, mem_addr_o[CAPB-1:0]} >= tbl_wcap[CAPB:0]) :
                             mem_vtx_o ? ({1'b0, mem_addr_o[CAPB-1:0]} >= VTX_WORDS_CAP[CAPB:0]) :
                             mem_sel_o ? ({1'b0, mem_addr_o[CAPB-1:0]} >= TRI_WORDS_CAP[CAPB:0])
                                       : ({1'b0, mem_addr_o[CAPB-1:0]} >= NODE_WORDS_CAP[CAPB:0]));
    frame_crc u_mcrc (
        .crc_i  (mcrc_q),
        .byte_i (mdata),
        .crc_o  (mcrc_next)
    );

    // WRITE range check
    wire [LW-1:0] wcount = (len_q - 5) >> 2;
    // an address at or above 2^CAPB is beyond both memories; below it, addr + count is
    // formed in EW bits, which cannot wrap
    wire          addr_hi = |word_sr_q[31:CAPB];
    wire [EW-1:0] wend    = {{(EW-CAPB){1'b0}}, word_sr_q[CAPB-1:0]} + {{(EW-LW){1'b0}}, wcount};
    wire        wmem_vtx = (VTX_CAP > 0) && (wmem_q == MEM_VTX);
    // the table a WRITE / MEMCRC names (0: none, a scene memory or a bad code)
    wire [1:0]  wtbl     = (FU == 0) ? 2'd0 : (wmem_q == MEM_MAT) ? 2'd1 :
                           (wmem_q == MEM_LIGHT) ? 2'd2 : (wmem_q == MEM_TMAT) ? 2'd3 : 2'd0;
    wire        wmem_ok  = (wmem_q == MEM_NODE) || (wmem_q == MEM_TRI) || wmem_vtx ||
                           (wtbl != 2'd0);
    // words in the table wtbl names (WRITE)
    wire [32:0] wtbl_cap = (wtbl == 2'd1) ? MAT_WORDS_CAP :
                           (wtbl == 2'd2) ? LIGHT_WORDS_CAP : TMAT_WORDS_CAP;
    wire        wrange_ok = !addr_hi && ((wmem_q == MEM_NODE) ? (wend <= NODE_WORDS_CAP[EW-1:0]) :
                                         (wtbl != 2'd0) ? (wend <= wtbl_cap[EW-1:0]) :
                                         wmem_vtx ? (wend <= VTX_WORDS_CAP[EW-1:0])
                                                  : (wend <= TRI_WORDS_CAP[EW-1:0]));

    // verilator lint_off UNUSEDSIGNAL
    wire        unused_tcap = &{1'b0, tbl_wcap, wtbl_cap};   // (compared in their low bits)
    // verilator lint_on UNUSEDSIGNAL

    // ---- response body ----
    reg  [15:0] rsp_plen;
    always @* begin
        case (rsp_kind_q)
            K_INFO:  rsp_plen = INFO_LEN;
            K_STATS: rsp_plen = (FU != 0 && rsp_cmd_q == RESP_FSTATS) ? FSTATS_LEN : STATS_LEN;
            K_CRC:   rsp_plen = MCANS_LEN;
            default: rsp_plen = 16'd1;
        endcase
    end
    wire [5:0] pidx = rsp_idx_q - 6'd4;
    assign rsp_last_o = ({10'd0, rsp_idx_q} == rsp_plen + 16'd3);
    always @* begin
        rsp_data_o = 8'h00;
        case (rsp_idx_q)
            6'd0: rsp_data_o = rsp_cmd_q;
            6'd1: rsp_data_o = seq_q;
            6'd2: rsp_data_o = rsp_plen[7:0];
            6'd3: rsp_data_o = rsp_plen[15:8];
            default: begin
                case (rsp_kind_q)
                    K_INFO:  rsp_data_o = info_rec[8*pidx +: 8];
                    K_STATS: rsp_data_o = snap_q[8*pidx +: 8];
                    K_CRC:   rsp_data_o = mcrc_rec[8*pidx[2:0] +: 8];
                    default: rsp_data_o = rsp_status_q;
                endcase
            end
        endcase
    end

    // RAYS: record byte rbyte_q goes straight to its place in the ray word
    genvar gr;
    generate
        for (gr = 0; gr < 37; gr = gr + 1) begin : g_ray_byte
            always @(posedge clk) begin
                if (state_q == X_RLOAD && byte_ok && rbyte_q == gr)
                    ray_sr_q[8*gr +: 8] <= b;
            end
        end
    endgenerate

    // FRAME: payload byte rd_idx_q goes straight to its place in frame_cfg_o (second pass)
    genvar gf;
    generate
        if (FU != 0) begin : g_fcfg
            for (gf = 0; gf < FRAME_REQ_BYTES + CAMERA_BYTES; gf = gf + 1) begin : g_byte
                always @(posedge clk) begin
                    if (rst)
                        fcfg_q[8*gf +: 8] <= 8'h00;
                    else if (state_q == X_FLOAD && byte_ok && rd_idx_q == gf)
                        fcfg_q[8*gf +: 8] <= b;
                end
            end
        end else begin : g_no_fcfg
            always @(posedge clk) fcfg_q <= {8*(FRAME_REQ_BYTES+CAMERA_BYTES){1'b0}};
        end
    endgenerate

    // FRAME check pass: the field ending at payload byte rd_idx_q is outside [frame_caps]
    wire [15:0] fword = word_in[31:16];
    wire        fbad  = ((rd_idx_q == FC_W32[LW-1:0]) &&
                         (fword == 16'd0 || {16'd0, fword} > FMAX_W32)) ||
                        ((rd_idx_q == FC_H32[LW-1:0]) &&
                         (fword == 16'd0 || {16'd0, fword} > FMAX_H32)) ||
                        ((rd_idx_q == FC_SPP32[LW-1:0]) &&
                         (fword == 16'd0 || {16'd0, fword} > FMAX_SPP32)) ||
                        ((rd_idx_q == FC_NL32[LW-1:0]) && ({24'd0, b} > FMAX_NL32)) ||
                        ((rd_idx_q == FC_NM32[LW-1:0]) &&
                         (fword == 16'd0 || {16'd0, fword} > FMAX_NM32));

    // ---- control ----
    always @(posedge clk) begin
        if (rst) begin
            state_q         <= X_IDLE;
            seq_q           <= 8'h00;
            len_q           <= {LW{1'b0}};
            rd_idx_q        <= {LW{1'b0}};
            rd_ph_q         <= 1'b0;
            word_sr_q       <= 32'd0;
            wmem_q          <= 8'h00;
            too_big_q       <= 1'b0;
            rem_q           <= {LW{1'b0}};
            rbyte_q         <= 6'd0;
            rsp_pend_q      <= 1'b0;
            rsp_cmd_q       <= 8'h00;
            rsp_kind_q      <= K_STATUS;
            rsp_status_q    <= 8'h00;
            rsp_idx_q       <= 6'd0;
            is_crc_q        <= 1'b0;
            mcrc_q          <= PROTO_CRC_INIT;
            mem_we_q      <= 1'b0;
            mem_sel_q     <= 1'b0;
            mem_vtx_q     <= 1'b0;
            mem_addr_q    <= 32'd0;
            stats_clear_q <= 1'b0;
            tbl_we_q       <= 1'b0;
            mem_tbl_q      <= 2'd0;
            fstats_clear_q <= 1'b0;
            frame_go_q     <= 1'b0;
            is_fst_q       <= 1'b0;
        end else begin
            mem_we_q      <= 1'b0;
            stats_clear_q <= 1'b0;
            tbl_we_q       <= 1'b0;
            fstats_clear_q <= 1'b0;
            frame_go_q     <= 1'b0;
            if (mem_we_o || tbl_we_o || (mcrc_step && rbyte_q == 6'd4))
                mem_addr_q <= mem_addr_o + 1'b1;
            // payload reader: every byte-consuming state_q alternates address / data cycles
            if (state_q == X_WHDR || state_q == X_WDATA || state_q == X_SCENE ||
                state_q == X_STATS || state_q == X_RLOAD || state_q == X_MEND ||
                state_q == X_FCHK || state_q == X_FLOAD || state_q == X_LINE) begin
                rd_ph_q <= !rd_ph_q;
                if (rd_ph_q) begin
                    rd_idx_q  <= rd_idx_q + 1'b1;
                    word_sr_q <= word_in;
                end
            end
            case (state_q)
                X_IDLE: begin
                    rd_idx_q   <= {LW{1'b0}};
                    rd_ph_q    <= 1'b0;
                    rsp_idx_q  <= 6'd0;
                    rsp_kind_q <= K_STATUS;
                    rsp_pend_q <= 1'b1;
                    too_big_q  <= 1'b0;
                    rbyte_q    <= 6'd0;
                    is_crc_q   <= 1'b0;
                    is_fst_q   <= 1'b0;
                    mcrc_q     <= PROTO_CRC_INIT;
                    if (frame_valid_i) begin
                        seq_q   <= frame_seq_i;
                        len_q   <= len_in;
                        rem_q   <= len_in;
                        state_q <= X_REL;
                        rsp_cmd_q <= RESP_ERROR;
                        if (frame_too_long_i) begin
                            rsp_status_q <= ST_TOO_LONG;
                        end else if (!frame_crc_ok_i) begin
                            rsp_status_q <= ST_BAD_CRC;
                        end else begin
                            case (frame_cmd_i)
                                CMD_INFO: begin
                                    if (frame_len_i == 16'd0) begin
                                        rsp_cmd_q  <= RESP_INFO;
                                        rsp_kind_q <= K_INFO;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                CMD_WRITE: begin
                                    if (frame_len_i >= 16'd9 && frame_len_i[1:0] == 2'b01) begin
                                        rsp_cmd_q <= RESP_WRITE;
                                        state_q   <= X_WHDR;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                CMD_SCENE: begin
                                    if (frame_len_i == SCENE_LEN) begin
                                        rsp_cmd_q <= RESP_SCENE;
                                        state_q   <= X_SCENE;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                CMD_RAYS: begin
                                    state_q <= X_RCHK;
                                end
                                CMD_STATS: begin
                                    if (frame_len_i == 16'd1)
                                        state_q <= X_STATS;
                                    else
                                        rsp_status_q <= ST_BAD_LENGTH;
                                end
                                CMD_ABORT: begin
                                    if (frame_len_i == 16'd0) begin
                                        rsp_cmd_q <= RESP_ABORT;
                                        state_q   <= X_ABORT;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                CMD_MEMCRC: begin
                                    if (MEMCRC == 0) begin
                                        rsp_status_q <= ST_UNKNOWN_CMD;
                                    end else if (frame_len_i == MEMCRC_LEN) begin
                                        rsp_cmd_q  <= RESP_MEMCRC;
                                        rsp_kind_q <= K_CRC;
                                        is_crc_q   <= 1'b1;
                                        state_q    <= X_WHDR;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                CMD_FRAME: begin
                                    if (FU == 0) begin
                                        rsp_status_q <= ST_UNKNOWN_CMD;
                                    end else if (frame_len_i == FCFG_LEN) begin
                                        state_q <= X_FCHK;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                CMD_LINE: begin
                                    if (FU == 0) begin
                                        rsp_status_q <= ST_UNKNOWN_CMD;
                                    end else if (frame_len_i == LREQ_LEN) begin
                                        state_q <= X_LINE;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                CMD_FSTATS: begin
                                    if (FU == 0) begin
                                        rsp_status_q <= ST_UNKNOWN_CMD;
                                    end else if (frame_len_i == 16'd1) begin
                                        is_fst_q <= 1'b1;
                                        state_q  <= X_STATS;
                                    end else begin
                                        rsp_status_q <= ST_BAD_LENGTH;
                                    end
                                end
                                default: begin
                                    rsp_status_q <= ST_UNKNOWN_CMD;
                                end
                            endcase
                        end
                    end
                end
                X_WHDR: begin
                    if (byte_ok) begin
                        if (rd_idx_q == 0)
                            wmem_q <= b;
                        if (rd_idx_q == 4)
                            state_q <= X_WCHK;
                    end
                end
                X_WCHK: begin
                    mem_tbl_q <= wtbl;
                    if (is_crc_q) begin
                        mem_sel_q  <= (wmem_q == MEM_TRI) || wmem_vtx;
                        mem_vtx_q  <= wmem_vtx;
                        mem_addr_q <= word_sr_q;
                        if (wmem_ok) begin
                            state_q <= X_MEND;
                        end else begin
                            rsp_status_q <= ST_OUT_OF_RANGE;
                            state_q      <= X_REL;
                        end
                    end else if (wmem_ok && wrange_ok) begin
                        mem_sel_q  <= (wmem_q == MEM_TRI) || wmem_vtx;
                        mem_vtx_q  <= wmem_vtx;
                        mem_addr_q <= word_sr_q;
                        state_q      <= X_WDATA;
                    end else begin
                        rsp_status_q <= ST_OUT_OF_RANGE;
                        state_q      <= X_REL;
                    end
                end
                X_WDATA: begin
                    if (byte_ok) begin
                        if (rd_idx_q[1:0] == 2'b00) begin   // bytes 5+4j..8+4j: word j ends at 8+4j
                            mem_we_q    <= (mem_tbl_q == 2'd0);
                            tbl_we_q    <= (mem_tbl_q != 2'd0);
                        end
                        if (last_byte) begin
                            rsp_status_q <= ST_OK;
                            state_q      <= X_REL;
                        end
                    end
                end
                X_SCENE: begin
                    if (byte_ok) begin
                        if ((rd_idx_q == SC_NODES_END && word_in > NODE_CAP_W) ||
                            (rd_idx_q == SC_TRIS_END && word_in > TRI_CAP_W))
                            too_big_q <= 1'b1;
                        if (rd_idx_q == SC_LAST) begin
                            rsp_status_q <= (too_big_q || (rd_idx_q == SC_VTX_END && word_in > VTX_CAP_W))
                                          ? ST_TOO_BIG : ST_OK;
                            state_q      <= X_REL;
                        end
                    end
                end
                X_MEND: begin
                    if (byte_ok && rd_idx_q == 8)
                        state_q <= X_MWAIT;
                end
                X_MWAIT: begin          // idle for a whole cycle with the core held off
                    rbyte_q <= 6'd1;
                    if (core_idle_i && rbyte_q == 6'd1) begin
                        rbyte_q <= 6'd0;
                        state_q <= X_MREAD;
                    end
                end
                X_MREAD: begin
                    if (rbyte_q == 6'd0) begin
                        if (mdone || maddr_bad) begin
                            rsp_status_q <= mdone ? ST_OK : ST_OUT_OF_RANGE;
                            state_q      <= X_REL;
                        end else begin
                            rbyte_q <= 6'd1;
                        end
                    end else begin
                        if (MEMCRC != 0)
                            mcrc_q <= mcrc_next;
                        rbyte_q <= (rbyte_q == 6'd4) ? 6'd0 : rbyte_q + 1'b1;
                    end
                end
                X_ABORT: begin
                    if (tx_idle_i) begin
                        rsp_status_q <= ST_OK;
                        state_q      <= X_REL;
                    end
                end
                X_STATS: begin
                    if (byte_ok) begin
                        rsp_kind_q      <= K_STATS;
                        state_q         <= X_REL;
                        if (FU != 0 && is_fst_q) begin
                            snap_q         <= {{(8*(STATS_BYTES-FRAME_STATS_BYTES)){1'b0}},
                                               fstats_i};
                            fstats_clear_q <= (b != 8'h00);
                            rsp_cmd_q      <= RESP_FSTATS;
                        end else begin
                            snap_q          <= stats_i;
                            stats_clear_q <= (b != 8'h00);
                            rsp_cmd_q       <= RESP_STATS;
                        end
                    end
                end
                X_RCHK: begin
                    if (rem_q >= RAYB[LW-1:0]) begin
                        rem_q <= rem_q - RAYB[LW-1:0];
                    end else if (rem_q == 0 && len_q != 0) begin
                        rsp_pend_q <= 1'b0;
                        state_q    <= X_RLOAD;
                    end else begin
                        rsp_status_q <= ST_BAD_LENGTH;
                        state_q      <= X_REL;
                    end
                end
                X_RLOAD: begin
                    if (byte_ok) begin
                        rbyte_q  <= rbyte_q + 1'b1;
                        if (rbyte_q == RAYB[5:0] - 1'b1)
                            state_q <= X_RPUSH;
                    end
                end
                X_RPUSH: begin
                    rbyte_q <= 6'd0;
                    if (ray_ready_i)
                        state_q <= (rd_idx_q == len_q) ? X_REL : X_RLOAD;
                end
                X_FCHK: begin
                    if (byte_ok) begin
                        if (fbad)
                            too_big_q <= 1'b1;
                        if (rd_idx_q == FC_LAST32[LW-1:0]) begin
                            if (too_big_q || fbad) begin
                                rsp_status_q <= ST_OUT_OF_RANGE;
                                state_q      <= X_REL;
                            end else begin
                                rd_idx_q <= {LW{1'b0}};     // again from byte 0: the copy
                                state_q  <= X_FLOAD;
                            end
                        end
                    end
                end
                X_FLOAD: begin
                    if (byte_ok && last_byte) begin
                        rsp_pend_q <= 1'b0;
                        frame_go_q <= 1'b1;
                        state_q    <= X_REL;
                    end
                end
                X_LINE: begin
                    if (byte_ok && last_byte)
                        state_q <= X_LPUSH;
                end
                X_LPUSH: begin
                    if (lreq_ready_i) begin
                        rsp_pend_q <= 1'b0;
                        state_q    <= X_REL;
                    end
                end
                X_REL: begin
                    state_q <= rsp_pend_q ? X_EMIT : X_IDLE;
                end
                X_EMIT: begin
                    if (rsp_ready_i) begin
                        rsp_idx_q <= rsp_idx_q + 1'b1;
                        if (rsp_last_o)
                            state_q <= X_IDLE;
                    end
                end
                default: state_q <= X_IDLE;
            endcase
        end
    end
endmodule
`default_nettype wire
