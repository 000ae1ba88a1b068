`default_nettype none
`include "sdram_timing.vh"
// rt_scene_sdram: the two scene memories (node and triangle records) in the ULX3S's SDRAM,
// each behind its own rt_rec_cache, sharing one sdram_ctrl.
//
// Core side: two record ports (docs/architecture.md "Scene memory"; see rt_rec_cache for the
// handshake): node records of NODE_REC_W words (hdr_o: the NODE_HDR_W scene-header words of
// a q16 node memory), triangle records of TRI_REC_W words. Upload side: cmd_exec's word
// writes (we_i, sel_i 0 node / 1 triangle or vertex memory, vtx_i the vertex memory, waddr_i
// in the packed layout, wdata_i), and the MEMCRC read-back (mrd_i, sel_i, vtx_i, waddr_i):
// rdata_o is the word at waddr_i once mrd_ready_o is high (the front end's wait for the core
// is held off until then), then each step of waddr_i by one. flush_i (ABORT) drops the
// responses the core no longer waits for.
//
// Triangle layouts: VTX_CAP = 0 keeps whole TRI_REC_W-word records in the triangle memory.
// VTX_CAP > 0 is the indexed layout (fw/protocol.toml [ilayout]): the triangle memory holds
// TRI_IWORDS-word index records, a third memory VTX_CAP vertices of VTX_WORDS words, each
// behind its own cache, and rt_tri_gather builds the TRI_REC_W-word record on the triangle
// port from an index record and its three vertices.
//
// SDRAM layout (32-bit word addresses, records at a power-of-two stride so that a record is
// one run of row hits): node memory at 0 (header words, if any, in the first stride), then
// the triangle memory at TRI_BASE, then the vertex memory at VTX_BASE. The arbiter takes the
// caches' requests in turn (round robin) and routes each read response to the cache that
// asked (responses come back in order).
// hit_o / miss_o: {triangle, node} pulses per record request; busy_o: writes or fills pending
// or the SDRAM still initialising (the simulator must keep clocking).
module rt_scene_sdram #(
    parameter integer CLOCK_HZ    = 30_000_000,
    parameter integer NODE_REC_W  = 14,      // words per node record
    parameter integer NODE_HDR_W  = 0,       // node memory header words
    parameter integer NODE_CAP    = 131071,  // node records
    parameter integer TRI_REC_W   = 13,
    parameter integer TRI_CAP     = 393216,
    parameter integer NODE_AW     = 21,      // upload word-address bits, node memory
    parameter integer TRI_AW      = 23,
    parameter integer NODE_IDX_W  = 17,      // record index bits
    parameter integer TRI_IDX_W   = 19,
    parameter integer TAG_W       = 1,
    parameter integer NODE_LINES  = 512,     // cache lines
    parameter integer TRI_LINES   = 512,
    parameter integer NODE_PIN    = 256,     // pinned records (top of the tree)
    parameter integer TRI_PIN     = 0,
    parameter integer VTX_CAP     = 0,       // vertices (0: record layout, no vertex memory)
    parameter integer VTX_AW      = 1,       // upload word-address bits, vertex memory
    parameter integer VTX_IDX_W   = 1,       // vertex index bits
    parameter integer VTX_LINES   = 512,
    parameter integer MISSES      = 4,       // outstanding line fills per cache
    parameter integer COL_W       = 9,       // SDRAM columns: 9 (32 MB), 10 (64 MB)
    parameter integer CAS         = 2,
    parameter integer RD_DELAY    = 0,       // read input stages (board clock phase)
    parameter integer T_INIT_NS   = 200_000, // SDRAM power-up wait
    parameter integer SD_AW       = 13 + 2 + COL_W - 1
) (
    input  wire                        clk,
    input  wire                        rst,          // power-up reset
    input  wire                        flush_i,      // ABORT
    // upload and MEMCRC read-back
    input  wire                        we_i,
    input  wire                        sel_i,
    input  wire                        vtx_i,
    input  wire [31:0]                 waddr_i,
    input  wire [31:0]                 wdata_i,
    input  wire                        mrd_i,
    output wire                        mrd_ready_o,
    output wire [31:0]                 rdata_o,
    output wire                        wr_overflow_o,
    // node record port
    input  wire                        node_req_valid_i,
    output wire                        node_req_ready_o,
    input  wire [NODE_IDX_W-1:0]       node_req_index_i,
    input  wire [TAG_W-1:0]            node_req_tag_i,
    output wire                        node_resp_valid_o,
    input  wire                        node_resp_ready_i,
    output wire [NODE_REC_W*32-1:0]    node_resp_data_o,
    output wire [TAG_W-1:0]            node_resp_tag_o,
    output wire [NODE_HDR_W*32+31:0]   hdr_o,
    // triangle record port
    input  wire                        tri_req_valid_i,
    output wire                        tri_req_ready_o,
    input  wire [TRI_IDX_W-1:0]        tri_req_index_i,
    input  wire [TAG_W-1:0]            tri_req_tag_i,
    output wire                        tri_resp_valid_o,
    input  wire                        tri_resp_ready_i,
    output wire [TRI_REC_W*32-1:0]     tri_resp_data_o,
    output wire [TAG_W-1:0]            tri_resp_tag_o,
    // status
    output wire [1:0]                  hit_o,        // (indexed: the vertex lookups count
    output wire [1:0]                  miss_o,       //  as triangle-memory ones)
    output wire                        busy_o,
    // SDRAM pins: the command bus (sdram_timing.vh), DQ split
    output wire [`SDRAM_CMD_W-1:0]     sdram_cmd_o,
    output wire [15:0]                 sdram_dq_o,
    output wire                        sdram_dq_oe_o,
    input  wire [15:0]                 sdram_dq_i
);
    `include "rt_protocol.vh"
    localparam [0:0]   INDEXED   = (VTX_CAP > 0) ? 1'b1 : 1'b0;
    localparam integer TMEM_W    = INDEXED ? TRI_IWORDS : TRI_REC_W;   // triangle-memory record
    localparam integer NSTRIDE   = 1 << $clog2(NODE_REC_W);
    localparam integer TSTRIDE   = 1 << $clog2(TMEM_W);
    localparam [63:0]  VSTRIDE   = 64'd1 << $clog2(VTX_WORDS);
    localparam integer NODE_SPAN = (NODE_CAP + ((NODE_HDR_W > 0) ? 1 : 0)) * NSTRIDE;
    localparam integer TRI_BASE  = ((NODE_SPAN + TSTRIDE - 1) / TSTRIDE) * TSTRIDE;
    localparam [63:0]  TRI_END   = {32'd0, TRI_BASE} + {32'd0, TRI_CAP} * TSTRIDE;
    localparam [63:0]  VTX_BASE  = ((TRI_END + VSTRIDE - 1) / VSTRIDE) * VSTRIDE;
    localparam [63:0]  SD_END    = INDEXED ? VTX_BASE + {32'd0, VTX_CAP} * VSTRIDE : TRI_END;
    localparam integer VTX_BASE_I = VTX_BASE[31:0];

    generate
        if (SD_END > (64'd1 << SD_AW) || (1 << NODE_IDX_W) < NODE_CAP ||
            (1 << TRI_IDX_W) < TRI_CAP || (INDEXED && (1 << VTX_IDX_W) < VTX_CAP) ||
            (INDEXED && TRI_REC_W != TRI_WORDS)) begin : g_bad_cap
            rtunit_param_error_rt_scene_sdram_capacity_exceeds_sdram u_err ();
        end
    endgenerate

    // ---------------------------------------------------------------- caches
    // client 0 node, 1 triangle (index records), 2 vertex memory
    wire [SD_AW-1:0] n_addr, t_addr, v_addr;
    wire [31:0]      n_wdata, t_wdata, v_wdata, n_mrd, t_mrd, v_mrd;
    wire             n_valid, n_ready, n_write, n_rvalid, n_rready;
    wire             t_valid, t_ready, t_write, t_rvalid, t_rready;
    wire             v_valid, v_ready, v_write, v_rvalid, v_rready;
    wire             n_mrdy, t_mrdy, v_mrdy, n_ovf, t_ovf, v_ovf, n_busy, t_busy, v_busy;
    wire             t_hit, t_miss, v_hit, v_miss;
    wire [31:0]      sd_rdata;
    wire             sel_t = sel_i && !vtx_i;
    wire             sel_v = sel_i && vtx_i;

    rt_rec_cache #(
        .REC_WORDS(NODE_REC_W), .HDR_WORDS(NODE_HDR_W), .AW(NODE_AW), .IDX_W(NODE_IDX_W),
        .TAG_W(TAG_W), .LINES(NODE_LINES), .PIN(NODE_PIN), .MISSES(MISSES),
        .SD_AW(SD_AW), .BASE(0)
    ) u_node (
        .clk(clk), .rst(rst), .flush_i(flush_i),
        .we_i(we_i && !sel_i), .waddr_i(waddr_i[NODE_AW-1:0]), .wdata_i(wdata_i),
        .wr_overflow_o(n_ovf),
        .mrd_i(mrd_i && !sel_i), .maddr_i(waddr_i[NODE_AW-1:0]), .mrd_ready_o(n_mrdy),
        .mrd_data_o(n_mrd),
        .req_valid_i(node_req_valid_i), .req_ready_o(node_req_ready_o),
        .req_index_i(node_req_index_i), .req_tag_i(node_req_tag_i),
        .resp_valid_o(node_resp_valid_o), .resp_ready_i(node_resp_ready_i),
        .resp_data_o(node_resp_data_o), .resp_tag_o(node_resp_tag_o), .hdr_o(hdr_o),
        .sd_req_valid_o(n_valid), .sd_req_ready_i(n_ready), .sd_req_addr_o(n_addr),
        .sd_req_write_o(n_write), .sd_req_wdata_o(n_wdata),
        .sd_rsp_valid_i(n_rvalid), .sd_rsp_ready_o(n_rready), .sd_rsp_data_i(sd_rdata),
        .hit_o(hit_o[0]), .miss_o(miss_o[0]), .busy_o(n_busy)
    );

    // the triangle memory's record port (whole records, or index records for the gather)
    wire                  tc_req_valid, tc_req_ready, tc_resp_valid, tc_resp_ready;
    wire [TRI_IDX_W-1:0]  tc_req_index;
    wire [TAG_W-1:0]      tc_req_tag, tc_resp_tag;
    wire [TMEM_W*32-1:0]  tc_resp_data;
    wire [31:0]           t_hdr_unused;
    rt_rec_cache #(
        .REC_WORDS(TMEM_W), .HDR_WORDS(0), .AW(TRI_AW), .IDX_W(TRI_IDX_W),
        .TAG_W(TAG_W), .LINES(TRI_LINES), .PIN(TRI_PIN), .MISSES(MISSES),
        .SD_AW(SD_AW), .BASE(TRI_BASE)
    ) u_tri (
        .clk(clk), .rst(rst), .flush_i(flush_i),
        .we_i(we_i && sel_t), .waddr_i(waddr_i[TRI_AW-1:0]), .wdata_i(wdata_i),
        .wr_overflow_o(t_ovf),
        .mrd_i(mrd_i && sel_t), .maddr_i(waddr_i[TRI_AW-1:0]), .mrd_ready_o(t_mrdy),
        .mrd_data_o(t_mrd),
        .req_valid_i(tc_req_valid), .req_ready_o(tc_req_ready),
        .req_index_i(tc_req_index), .req_tag_i(tc_req_tag),
        .resp_valid_o(tc_resp_valid), .resp_ready_i(tc_resp_ready),
        .resp_data_o(tc_resp_data), .resp_tag_o(tc_resp_tag),
        .hdr_o(t_hdr_unused),
        .sd_req_valid_o(t_valid), .sd_req_ready_i(t_ready), .sd_req_addr_o(t_addr),
        .sd_req_write_o(t_write), .sd_req_wdata_o(t_wdata),
        .sd_rsp_valid_i(t_rvalid), .sd_rsp_ready_o(t_rready), .sd_rsp_data_i(sd_rdata),
        .hit_o(t_hit), .miss_o(t_miss), .busy_o(t_busy)
    );

    generate
        if (INDEXED) begin : g_indexed
            wire                 vc_req_valid, vc_req_ready, vc_resp_valid, vc_resp_ready;
            wire [VTX_IDX_W-1:0] vc_req_index;
            wire [1:0]           vc_req_tag, vc_resp_tag;
            wire [VTX_WORDS*32-1:0] vc_resp_data;
            wire [31:0]          v_hdr_unused;
            wire                 ic_tag_unused;
            rt_rec_cache #(
                .REC_WORDS(VTX_WORDS), .HDR_WORDS(0), .AW(VTX_AW), .IDX_W(VTX_IDX_W),
                .TAG_W(2), .LINES(VTX_LINES), .PIN(0), .MISSES(MISSES),
                .SD_AW(SD_AW), .BASE(VTX_BASE_I)
            ) u_vtx (
                .clk(clk), .rst(rst), .flush_i(flush_i),
                .we_i(we_i && sel_v), .waddr_i(waddr_i[VTX_AW-1:0]), .wdata_i(wdata_i),
                .wr_overflow_o(v_ovf),
                .mrd_i(mrd_i && sel_v), .maddr_i(waddr_i[VTX_AW-1:0]), .mrd_ready_o(v_mrdy),
                .mrd_data_o(v_mrd),
                .req_valid_i(vc_req_valid), .req_ready_o(vc_req_ready),
                .req_index_i(vc_req_index), .req_tag_i(vc_req_tag),
                .resp_valid_o(vc_resp_valid), .resp_ready_i(vc_resp_ready),
                .resp_data_o(vc_resp_data), .resp_tag_o(vc_resp_tag),
                .hdr_o(v_hdr_unused),
                .sd_req_valid_o(v_valid), .sd_req_ready_i(v_ready), .sd_req_addr_o(v_addr),
                .sd_req_write_o(v_write), .sd_req_wdata_o(v_wdata),
                .sd_rsp_valid_i(v_rvalid), .sd_rsp_ready_o(v_rready), .sd_rsp_data_i(sd_rdata),
                .hit_o(v_hit), .miss_o(v_miss), .busy_o(v_busy)
            );
            rt_tri_gather #(
                .IDX_W(TRI_IDX_W), .VTX_IDX_W(VTX_IDX_W), .TAG_W(TAG_W),
                .TREC_W(TRI_WORDS * 32), .IREC_W(TRI_IWORDS * 32), .VREC_W(VTX_WORDS * 32)
            ) u_gather (
                .clk(clk), .rst(rst || flush_i),
                .req_valid_i(tri_req_valid_i), .req_ready_o(tri_req_ready_o),
                .req_index_i(tri_req_index_i), .req_tag_i(tri_req_tag_i),
                .resp_valid_o(tri_resp_valid_o), .resp_ready_i(tri_resp_ready_i),
                .resp_data_o(tri_resp_data_o), .resp_tag_o(tri_resp_tag_o),
                .ireq_valid_o(tc_req_valid), .ireq_ready_i(tc_req_ready),
                .ireq_index_o(tc_req_index), .ireq_tag_o(ic_tag_unused),
                .iresp_valid_i(tc_resp_valid), .iresp_ready_o(tc_resp_ready),
                .iresp_data_i(tc_resp_data), .iresp_tag_i(1'b0),
                .vreq_valid_o(vc_req_valid), .vreq_ready_i(vc_req_ready),
                .vreq_index_o(vc_req_index), .vreq_tag_o(vc_req_tag),
                .vresp_valid_i(vc_resp_valid), .vresp_ready_o(vc_resp_ready),
                .vresp_data_i(vc_resp_data), .vresp_tag_i(vc_resp_tag)
            );
            assign tc_req_tag = {TAG_W{1'b0}};
            // verilator lint_off UNUSEDSIGNAL
            wire unused_ix = &{1'b0, v_hdr_unused, ic_tag_unused, tc_resp_tag};
            // verilator lint_on UNUSEDSIGNAL
        end else begin : g_records
            assign tc_req_valid     = tri_req_valid_i;
            assign tri_req_ready_o  = tc_req_ready;
            assign tc_req_index     = tri_req_index_i;
            assign tc_req_tag       = tri_req_tag_i;
            assign tri_resp_valid_o = tc_resp_valid;
            assign tc_resp_ready    = tri_resp_ready_i;
            assign tri_resp_data_o  = tc_resp_data;
            assign tri_resp_tag_o   = tc_resp_tag;
            assign {v_valid, v_write, v_rready, v_mrdy, v_ovf, v_busy, v_hit, v_miss} = 8'd0;
            assign v_addr  = {SD_AW{1'b0}};
            assign v_wdata = 32'd0;
            assign v_mrd   = 32'd0;
            // verilator lint_off UNUSEDSIGNAL
            wire unused_rec = &{1'b0, vtx_i, v_ready, v_rvalid};
            // verilator lint_on UNUSEDSIGNAL
        end
    endgenerate
    assign hit_o[1]      = t_hit || v_hit;               // never both in one cycle (the
    assign miss_o[1]     = t_miss || v_miss;             // gather asks one memory at a time)
    assign mrd_ready_o   = sel_v ? v_mrdy : sel_t ? t_mrdy : n_mrdy;
    assign rdata_o       = sel_v ? v_mrd : sel_t ? t_mrd : n_mrd;
    assign wr_overflow_o = n_ovf || t_ovf || v_ovf;

    // ---------------------------------------------------------------- arbiter
    // round robin over the three clients; the owner of each read in flight, in request order
    localparam [1:0] C_NODE = 2'd0, C_TRI = 2'd1, C_VTX = 2'd2;
    wire        own_in_ready, own_valid;
    wire [1:0]  own_head;
    wire [4:0]  own_count;
    reg  [1:0]  last_q;                                      // client of the last grant
    reg  [1:0]  pick;
    wire        sd_ready, sd_rvalid;
    always @* begin
        pick = C_NODE;
        case (last_q)
            C_NODE:  pick = t_valid ? C_TRI : v_valid ? C_VTX : C_NODE;
            C_TRI:   pick = v_valid ? C_VTX : n_valid ? C_NODE : C_TRI;
            default: pick = n_valid ? C_NODE : t_valid ? C_TRI : C_VTX;
        endcase
    end
    wire        g_valid = (pick == C_TRI) ? t_valid : (pick == C_VTX) ? v_valid : n_valid;
    wire        g_write = (pick == C_TRI) ? t_write : (pick == C_VTX) ? v_write : n_write;
    wire [SD_AW-1:0] g_addr  = (pick == C_TRI) ? t_addr : (pick == C_VTX) ? v_addr : n_addr;
    wire [31:0]      g_wdata = (pick == C_TRI) ? t_wdata : (pick == C_VTX) ? v_wdata : n_wdata;
    wire        g_ok    = g_write || own_in_ready;           // a read needs an owner slot
    wire        sd_fire = g_valid && g_ok && sd_ready;
    assign n_ready = sd_ready && g_ok && pick == C_NODE;
    assign t_ready = sd_ready && g_ok && pick == C_TRI;
    assign v_ready = sd_ready && g_ok && pick == C_VTX;
    always @(posedge clk) begin
        if (rst)          last_q <= C_NODE;
        else if (sd_fire) last_q <= pick;
    end
    wire        head_ready = (own_head == C_TRI) ? t_rready :
                             (own_head == C_VTX) ? v_rready : n_rready;
    sync_fifo #(.WIDTH(2), .DEPTH(16)) u_owner (
        .clk(clk), .rst(rst),
        .in_valid_i(sd_fire && !g_write), .in_ready_o(own_in_ready), .in_data_i(pick),
        .out_valid_o(own_valid), .out_ready_i(sd_rvalid && head_ready),
        .out_data_o(own_head), .count_o(own_count)
    );
    assign n_rvalid = sd_rvalid && own_valid && own_head == C_NODE;
    assign t_rvalid = sd_rvalid && own_valid && own_head == C_TRI;
    assign v_rvalid = sd_rvalid && own_valid && own_head == C_VTX;

    wire init_done;
    sdram_ctrl #(
        .CLOCK_HZ(CLOCK_HZ), .CAS(CAS), .ROW_W(13), .COL_W(COL_W), .BANK_W(2),
        .RD_DELAY(RD_DELAY), .T_INIT_NS(T_INIT_NS)
    ) u_ctrl (
        .clk(clk), .rst(rst), .init_done_o(init_done),
        .req_valid_i(g_valid && g_ok), .req_ready_o(sd_ready),
        .req_addr_i(g_addr), .req_write_i(g_write),
        .req_wdata_i(g_wdata), .req_mask_i(4'hF),
        .rsp_valid_o(sd_rvalid), .rsp_ready_i(head_ready),
        .rsp_rdata_o(sd_rdata),
        .sdram_cmd_o(sdram_cmd_o), .sdram_dq_o(sdram_dq_o),
        .sdram_dq_oe_o(sdram_dq_oe_o), .sdram_dq_i(sdram_dq_i)
    );

    assign busy_o = n_busy || t_busy || v_busy || !init_done;

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, own_count, t_hdr_unused, waddr_i};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
