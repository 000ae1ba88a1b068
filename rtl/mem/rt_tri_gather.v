`default_nettype none
// rt_tri_gather: the triangle record port of the indexed triangle layout. Triangle memory
// holds TRI_IWORDS-word index records (three vertex indices of VTX_INDEX_BITS bits each,
// fw/protocol.toml [ilayout]), vertex memory VTX_WORDS-word vertices (x y z in the device's
// float format); this unit answers a request for triangle record i with the whole TRI_WORDS
// record the watertight core reads: p0 p1 p2 (the three vertices), n = 0 (rt_tri_wt does not
// read it) and prim = i (the host maps record index -> primitive with the BVH permutation).
//
// Upstream (the core side, the record port of docs/architecture.md "Scene memory"):
// req_valid_i / req_ready_o / req_index_i / req_tag_i, resp_valid_o / resp_ready_i /
// resp_data_o (word k at bits 32k+31..32k) / resp_tag_o (the request's tag). One triangle is
// gathered at a time (the sequential core keeps one request outstanding): req_ready_o is high
// only when idle.
//
// Downstream: two record ports, typically rt_rec_caches over SDRAM. For request i the unit
// reads index record i (ireq_*, tag 0; iresp_*), then requests the three vertices back to back
// with tags 0, 1, 2 (vreq_*), all outstanding at once; their responses (vresp_*) may come in
// any order (a cache answers hits under misses) and are placed by tag. When all three are in,
// the record is offered upstream. rst (also the ABORT soft reset: the memories drop the
// responses owed at the same time) returns to idle. A vertex index at or beyond the memory's
// capacity is the host's to prevent (rtunit.model.bvh.index_triangles never writes one).
module rt_tri_gather #(
    parameter integer IDX_W     = 20,   // triangle record index bits
    parameter integer VTX_IDX_W = 20,   // vertex index bits (<= VTX_INDEX_BITS)
    parameter integer TAG_W     = 1,
    // record widths in bits, from the instantiating module's rt_protocol.vh (checked here):
    parameter integer TREC_W    = 416,  // TRI_WORDS * 32
    parameter integer IREC_W    = 64,   // TRI_IWORDS * 32
    parameter integer VREC_W    = 96    // VTX_WORDS * 32
) (
    input  wire                          clk,
    input  wire                          rst,
    // upstream record port (TRI_WORDS-word records)
    input  wire                          req_valid_i,
    output wire                          req_ready_o,
    input  wire [IDX_W-1:0]              req_index_i,
    input  wire [TAG_W-1:0]              req_tag_i,
    output wire                          resp_valid_o,
    input  wire                          resp_ready_i,
    output wire [TREC_W-1:0]             resp_data_o,
    output wire [TAG_W-1:0]              resp_tag_o,
    // index records
    output wire                          ireq_valid_o,
    input  wire                          ireq_ready_i,
    output wire [IDX_W-1:0]              ireq_index_o,
    output wire                          ireq_tag_o,
    input  wire                          iresp_valid_i,
    output wire                          iresp_ready_o,
    input  wire [IREC_W-1:0]             iresp_data_i,
    input  wire                          iresp_tag_i,
    // vertices
    output wire                          vreq_valid_o,
    input  wire                          vreq_ready_i,
    output wire [VTX_IDX_W-1:0]          vreq_index_o,
    output wire [1:0]                    vreq_tag_o,
    input  wire                          vresp_valid_i,
    output wire                          vresp_ready_o,
    input  wire [VREC_W-1:0]             vresp_data_i,
    input  wire [1:0]                    vresp_tag_i
);
    `include "rt_protocol.vh"
    localparam integer VB           = VTX_INDEX_BITS;
    localparam integer PRIM_WORD    = TRI_WORDS - 1;         // the record's last word
    localparam integer N_BITS       = (PRIM_WORD - 3 * VTX_WORDS) * 32;  // n: zero

    generate
        if (TREC_W != TRI_WORDS * 32 || IREC_W != TRI_IWORDS * 32 || VREC_W != VTX_WORDS * 32 ||
            PRIM_WORD <= 3 * VTX_WORDS || 3 * VB > IREC_W || VTX_IDX_W > VB ||
            VTX_IDX_W < 1 || IDX_W < 1 || IDX_W > 32 || TAG_W < 1) begin : g_bad
            rtunit_param_error_rt_tri_gather_params u_err ();
        end
    endgenerate

    localparam [2:0] G_IDLE  = 3'd0,   // waiting for a request
                     G_IREQ  = 3'd1,   // index record requested
                     G_IWAIT = 3'd2,   // waiting for the index record
                     G_VREQ  = 3'd3,   // requesting vertex vk_q
                     G_VWAIT = 3'd4,   // waiting for the last vertices
                     G_RESP  = 3'd5;   // record offered upstream

    reg [2:0]             state_q, state_d;
    reg [IDX_W-1:0]       idx_q;
    reg [TAG_W-1:0]       tag_q;
    reg [3*VTX_IDX_W-1:0] vi_q;                              // the three vertex indices
    reg [1:0]             vk_q;                              // next vertex to request
    reg [2:0]             got_q;                             // vertices received
    reg [VREC_W-1:0]      p_q [0:2];

    wire v_take  = vresp_valid_i && vresp_ready_o;
    wire v_fire  = vreq_valid_o && vreq_ready_i;
    wire [2:0] got_now = got_q | (v_take ? (3'b001 << vresp_tag_i) : 3'b000);

    always @* begin
        state_d = state_q;
        case (state_q)
            G_IDLE:  if (req_valid_i)                     state_d = G_IREQ;
            G_IREQ:  if (ireq_ready_i)                    state_d = G_IWAIT;
            G_IWAIT: if (iresp_valid_i)                   state_d = G_VREQ;
            G_VREQ:  if (v_fire && vk_q == 2'd2)          state_d = G_VWAIT;
            G_VWAIT: if (got_now == 3'b111)               state_d = G_RESP;
            G_RESP:  if (resp_ready_i)                    state_d = G_IDLE;
            default:                                      state_d = G_IDLE;
        endcase
    end

    genvar gk;
    generate
        for (gk = 0; gk < 3; gk = gk + 1) begin : g_vtx
            always @(posedge clk) begin
                if (state_q == G_IWAIT && iresp_valid_i)
                    vi_q[gk*VTX_IDX_W +: VTX_IDX_W] <= iresp_data_i[gk*VB +: VTX_IDX_W];
                if (v_take && vresp_tag_i == gk)
                    p_q[gk] <= vresp_data_i;
            end
        end
    endgenerate

    always @(posedge clk) begin
        if (rst) begin
            state_q <= G_IDLE;
            vk_q    <= 2'd0;
            got_q   <= 3'b000;
        end else begin
            state_q <= state_d;
            if (state_q == G_IDLE)
                got_q <= 3'b000;
            else
                got_q <= got_now;
            if (state_q == G_IWAIT)
                vk_q <= 2'd0;
            else if (v_fire)
                vk_q <= vk_q + 2'd1;
        end
        if (state_q == G_IDLE && req_valid_i) begin
            idx_q <= req_index_i;
            tag_q <= req_tag_i;
        end
    end

    assign req_ready_o   = (state_q == G_IDLE);
    assign ireq_valid_o  = (state_q == G_IREQ);
    assign ireq_index_o  = idx_q;
    assign ireq_tag_o    = 1'b0;
    assign iresp_ready_o = (state_q == G_IWAIT);
    assign vreq_valid_o  = (state_q == G_VREQ);
    assign vreq_index_o  = vi_q[vk_q*VTX_IDX_W +: VTX_IDX_W];
    assign vreq_tag_o    = vk_q;
    assign vresp_ready_o = (state_q == G_VREQ) || (state_q == G_VWAIT);

    wire [31:0] prim = {{(32-IDX_W){1'b0}}, idx_q};
    assign resp_valid_o = (state_q == G_RESP);
    assign resp_data_o  = {prim, {N_BITS{1'b0}}, p_q[2], p_q[1], p_q[0]};
    assign resp_tag_o   = tag_q;

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, iresp_tag_i, iresp_data_i};
    // verilator lint_on UNUSEDSIGNAL

`ifdef FORMAL
    // ---------------------------------------------------------------------------------------
    // Properties (SymbiYosys, formal/rt_tri_gather.sby). Reset in the first cycle; the two
    // memories answer only what was asked (an index response only while one is owed, a
    // vertex response only with the tag of an owed request). Shadow state: the accepted
    // request, the index record taken, which vertex tags are owed and the data each brought.
    // Proven: one index request at a time, vertex requests only after the index record, each
    // tag once per triangle, with the index the record gives it; the response only when all
    // three vertices are in, holding still until taken, carrying p0 p1 p2 from the answers
    // to tags 0 1 2, n = 0, prim = the accepted index and the accepted tag.
    // ---------------------------------------------------------------------------------------
    `include "formal_past.vh"

    reg                f_iowed;                               // index response owed
    reg  [2:0]         f_vowed, f_vgot;                       // vertex tags owed / answered
    reg  [IDX_W-1:0]   f_idx;
    reg  [TAG_W-1:0]   f_tag;
    reg  [IREC_W-1:0]  f_irec;
    reg  [VREC_W-1:0]  f_vd [0:2];
    wire f_acc  = req_valid_i && req_ready_o;
    wire f_ifire = ireq_valid_o && ireq_ready_i;
    wire f_itake = iresp_valid_i && iresp_ready_o;
    always @* if (!f_iowed) assume(!iresp_valid_i);
    always @* if (vresp_valid_i) assume(vresp_tag_i != 2'd3 && f_vowed[vresp_tag_i]);
    always @(posedge clk) begin
        if (rst) begin
            f_iowed <= 1'b0;
            f_vowed <= 3'b000;
            f_vgot  <= 3'b000;
        end else begin
            if (f_ifire) f_iowed <= 1'b1;
            else if (f_itake) f_iowed <= 1'b0;
            f_vowed <= (f_vowed | (v_fire ? (3'b001 << vreq_tag_o) : 3'b000))
                       & ~(v_take ? (3'b001 << vresp_tag_i) : 3'b000);
            if (f_acc) f_vgot <= 3'b000;
            else if (v_take) f_vgot <= f_vgot | (3'b001 << vresp_tag_i);
        end
        if (f_acc) begin
            f_idx <= req_index_i;
            f_tag <= req_tag_i;
        end
        if (f_itake) f_irec <= iresp_data_i;
        if (v_take) f_vd[vresp_tag_i] <= vresp_data_i;
    end

    always @* begin
        if (f_past_valid && !rst) begin
            // bookkeeping the induction needs: the state and the shadow agree
            assert(state_q <= G_RESP);
            assert(f_iowed == (state_q == G_IWAIT));
            assert((f_vowed & f_vgot) == 3'b000);
            assert(got_q == f_vgot || state_q == G_IDLE);
            if (state_q == G_IDLE || state_q == G_IREQ || state_q == G_IWAIT)
                assert(f_vowed == 3'b000 && (state_q == G_IDLE || f_vgot == 3'b000));
            if (state_q == G_VREQ) begin
                assert(vk_q <= 2'd2);
                assert((f_vowed | f_vgot) == ((3'b001 << vk_q) - 3'b001));
            end
            if (state_q == G_VWAIT) assert((f_vowed | f_vgot) == 3'b111 && f_vgot != 3'b111);
            if (state_q != G_IDLE && state_q != G_IREQ && state_q != G_IWAIT)
                assert(vi_q == {f_irec[2*VB +: VTX_IDX_W], f_irec[VB +: VTX_IDX_W],
                                f_irec[0 +: VTX_IDX_W]});
            if (state_q != G_IDLE) assert(idx_q == f_idx && tag_q == f_tag);
            if (f_vgot[0]) assert(p_q[0] == f_vd[0]);
            if (f_vgot[1]) assert(p_q[1] == f_vd[1]);
            if (f_vgot[2]) assert(p_q[2] == f_vd[2]);
            // the contract
            if (req_ready_o) assert(!f_iowed && f_vowed == 3'b000);
            if (ireq_valid_o) assert(!f_iowed && f_vowed == 3'b000);
            if (vreq_valid_o) begin
                assert(!f_iowed && !f_vowed[vreq_tag_o] && !f_vgot[vreq_tag_o]);
                assert(vreq_index_o == f_irec[vreq_tag_o * VB +: VTX_IDX_W]);
            end
            if (resp_valid_o) begin
                assert(f_vgot == 3'b111 && f_vowed == 3'b000 && !f_iowed);
                assert(resp_tag_o == f_tag);
                assert(resp_data_o == {{(32-IDX_W){1'b0}}, f_idx, {N_BITS{1'b0}},
                                       f_vd[2], f_vd[1], f_vd[0]});
            end
        end
    end
    always @(posedge clk) begin
        if (f_past_valid && !rst && !$past(rst) && $past(resp_valid_o && !resp_ready_i)) begin
            assert(resp_valid_o && $stable(resp_data_o) && $stable(resp_tag_o));
        end
    end
`endif
endmodule
`default_nettype wire
