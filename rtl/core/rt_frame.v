`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// rt_frame: the frame unit (docs/frame.md): camera rays, direct-light shading with shadow
// rays and pixels made on the chip, bit for bit rtunit.model.frame.render_frame.
//
//   FRAME registers (cfg_i, go_i) -> pixel assignment -> N_PATH path contexts
//   rt_raygen (own fp_add / fp_mul) -> primary ray -> core -> hit FIFO -> record, TMAT and
//   material loads -> rt_shade (HIT / MISS, LIGHT_* per light, SHADOW_LIT, ACCUM, FINISH on
//   its own fp_add, fp_mul, fp_div, fp_sqrt) -> shadow rays -> ... -> rt_srgb x 3 -> pixel
//   stream to the line buffer (rt_linebuf in the front end)
//   rt_ftables: MEM LIGHT / MAT / TMAT (written by cmd_exec, read back for MEMCRC)
//
// One context renders one pixel: its samples one after another, per sample the primary ray
// then one shadow ray per light that casts one, in light order; a context has at most one
// ray in the core and one program in rt_shade, so every operation of a pixel happens in the
// model's order whatever the interleaving with other contexts. A single dispatcher serves
// the contexts one event at a time, in this priority: a finished program, a returned hit, a
// generated direction, a raygen request, a new pixel (only rows below row_limit_i).
//
// Ray ids: bit FRAME_ID_BIT set, bits [CW+EPW-1:CW] the frame's epoch (hits of an earlier
// FRAME are dropped), bits [CW-1:0] the context. Hits come with the record index of the hit
// triangle (hit_rec_i); the unit reads the record's p0 e1 e2 n (p0 p1 p2 n watertight) words
// on the triangle word port (trq_* / trs_*: a word TRI_WORDS*rec + k, the response in order
// some cycles later, no backpressure).
//
// Driving it: go_i (one cycle) starts the frame held in cfg_i (frame_req then camera bytes;
// stable until the next go_i) and forgets any frame in progress (its contexts, programs and
// FP operations; its rays still in the core come back with an old epoch and are dropped);
// rst (the core's reset, with ABORT) ends it. The tables' MEMCRC read side (mrd_i) takes
// over their ports only while the unit is idle (busy_o low): the front end's MEMCRC waits
// for that before it reads. busy_o is high while a context works or a ray or hit of the unit is in
// flight. The table ports are cmd_exec's (rt_ftables).
module rt_frame #(
    parameter integer EXP_W       = 8,
    parameter integer MAN_W       = 23,
    parameter integer INTERSECTOR = 0,     // 0 Moller-Trumbore records, 1 watertight
    parameter integer N_PATH      = 4,     // path contexts (a power of two, 2..32)
    parameter integer TRI_CAP     = 1024,  // triangle records
    parameter integer TRI_AW      = 14,    // triangle memory word address bits
    parameter integer TIW         = 10,    // record index bits (>= clog2(TRI_CAP))
    parameter integer ADD_STAGES  = 2,
    parameter integer MUL_STAGES  = 2
) (
    input  wire                   clk,
    input  wire                   rst,
    // frame control (front end)
    input  wire                   go_i,
    input  wire [8*(FRAME_REQ_BYTES+CAMERA_BYTES)-1:0] cfg_i,
    input  wire [15:0]            row_limit_i,
    // tables (cmd_exec)
    input  wire                   tbl_we_i,
    input  wire [1:0]             tbl_i,
    input  wire [31:0]            tbl_addr_i,
    input  wire [31:0]            tbl_wdata_i,
    input  wire                   mrd_i,
    output wire [31:0]            tbl_rdata_o,
    // rays to the core
    output wire                   ray_valid_o,
    input  wire                   ray_ready_i,
    output wire [`RT_RAY_W-1:0]   ray_data_o,
    // hits of the unit's rays
    input  wire                   hit_valid_i,
    output wire                   hit_ready_o,
    input  wire [`RT_HIT_W-1:0]   hit_data_i,
    input  wire [TIW-1:0]         hit_rec_i,
    // triangle record words
    output wire                   trq_valid_o,
    input  wire                   trq_ready_i,
    output wire [TRI_AW-1:0]      trq_addr_o,
    input  wire                   trs_valid_i,
    input  wire [31:0]            trs_data_i,
    // pixels to the line buffer
    output wire                   pix_valid_o,
    input  wire                   pix_ready_i,
    output wire [15:0]            pix_x_o,
    output wire [15:0]            pix_y_o,
    output wire [23:0]            pix_rgb_o,    // {b, g, r}
    // FSTATS pulses
    output wire                   fray_primary_o,
    output wire                   fray_shadow_o,
    output wire                   busy_o
);
    // verilator lint_off UNUSEDPARAM
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
`include "rt_shade_prog.vh"
`include "rt_srgb_rom.vh"
    // verilator lint_on UNUSEDPARAM

    localparam integer W    = 1 + EXP_W + MAN_W;
    `include "rt_fpu_port.vh"
    localparam integer CW   = $clog2(N_PATH);
    localparam integer EPW  = 4;                          // epoch bits in the ray id
    localparam integer CB   = FRAME_REQ_BYTES;            // camera bytes start here
    localparam integer YW   = (MAN_W + 1 < 12) ? MAN_W + 1 : 12;
    localparam integer XW   = (MAN_W + 1 < 10) ? MAN_W + 1 : 10;
    localparam integer BIAS = (1 << (EXP_W - 1)) - 1;
    localparam [W-1:0] ONE  = {2'b00, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    localparam [W-1:0] PINF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    localparam integer HF_W = CW + EPW + 1 + 2 * W + TIW; // hit FIFO word

    generate
        if ((1 << CW) != N_PATH || N_PATH < 2 || N_PATH > 32 || W > 32 ||
            (1 << TIW) < TRI_CAP || CW + EPW >= FRAME_ID_BIT) begin : g_bad
            rtunit_param_error_rt_frame u_err ();
        end
    endgenerate

    // the word of a record holding byte offset o (o / 4, the low bits)
    // verilator lint_off UNUSEDSIGNAL
    function [3:0] wordof;
        input integer o;
        reg [31:0] t;
        begin
            t = o / 4;
            wordof = t[3:0];
        end
    endfunction
    // verilator lint_on UNUSEDSIGNAL

    // ------------------------------------------------------------------ FRAME fields
    function [W-1:0] cf;           // a float field of cfg_i at byte offset o
        input integer o;
        cf = cfg_i[8*o +: W];
    endfunction
    wire [15:0] f_w     = cfg_i[8*FRAME_REQ_OFF_WIDTH +: 16];
    wire [15:0] f_h     = cfg_i[8*FRAME_REQ_OFF_HEIGHT +: 16];
    wire [15:0] f_spp   = cfg_i[8*FRAME_REQ_OFF_SPP +: 16];
    wire [7:0]  f_flags = cfg_i[8*FRAME_REQ_OFF_FLAGS +: 8];
    wire [7:0]  f_ulp   = cfg_i[8*FRAME_REQ_OFF_ULP_SHIFT +: 8];
    wire [31:0] f_seed  = cfg_i[8*FRAME_REQ_OFF_SEED +: 32];
    wire [7:0]  f_nl    = cfg_i[8*FRAME_REQ_OFF_N_LIGHTS +: 8];
    wire [15:0] f_nm    = cfg_i[8*FRAME_REQ_OFF_N_MATERIALS +: 16];

    // ------------------------------------------------------------------ tables
    wire [2*FRAME_MAX_LIGHTS-1:0] kinds;
    wire [31:0] lt_data, mt_data;
    wire [7:0]  tm_mat;
    reg         lt_en;
    reg  [2:0]  lt_light;
    reg  [3:0]  lt_word;
    reg         mt_en_q, tm_en_q;
    reg  [7:0]  mt_index_q;
    reg  [2:0]  mt_word_q;
    reg  [TIW-1:0] tm_rec_q;
    rt_ftables #(.TRI_CAP(TRI_CAP), .MAX_LIGHTS(FRAME_MAX_LIGHTS),
                 .MAX_MATERIALS(FRAME_MAX_MATERIALS), .TIW(TIW)) u_tables (
        .clk(clk), .rst(rst), .we_i(tbl_we_i), .tbl_i(tbl_i), .addr_i(tbl_addr_i),
        .wdata_i(tbl_wdata_i), .mrd_i(mrd_i && !busy_o), .crc_rdata_o(tbl_rdata_o),
        .lt_en_i(lt_en), .lt_light_i(lt_light), .lt_word_i(lt_word), .lt_data_o(lt_data),
        .kind_o(kinds), .mt_en_i(mt_en_q), .mt_index_i(mt_index_q), .mt_word_i(mt_word_q),
        .n_mat_i(f_nm), .mt_data_o(mt_data), .tm_en_i(tm_en_q), .tm_rec_i(tm_rec_q),
        .tm_mat_o(tm_mat)
    );

    // ------------------------------------------------------------------ contexts
    localparam [2:0] C_FREE   = 3'd0,   // no pixel
                     C_GEN    = 3'd1,   // wants its camera ray generated
                     C_GENW   = 3'd2,   // raygen works on it
                     C_TRACE  = 3'd3,   // primary ray in the core
                     C_SHADE  = 3'd4,   // a program runs (c_prog)
                     C_SHADOW = 3'd5;   // shadow ray in the core
    reg [2:0]  c_st    [0:N_PATH-1];
    reg [3:0]  c_prog  [0:N_PATH-1];
    reg [15:0] c_x     [0:N_PATH-1];
    reg [15:0] c_y     [0:N_PATH-1];
    reg [31:0] c_pix   [0:N_PATH-1];
    reg [8:0]  c_smp   [0:N_PATH-1];
    reg [2:0]  c_light [0:N_PATH-1];
    reg [N_PATH-1:0] done_pend_q;

    // ------------------------------------------------------------------ rt_shade and its units
    wire              sh_start_ready, sh_done, sh_src_en, sh_x_ready, sh_x_rvalid;
    wire [CW-1:0]     sh_done_ctx, sh_src_ctx;
    wire [5:0]        sh_src_addr;
    reg  [W-1:0]      sh_src_data;
    wire [W-1:0]      sh_x_rdata;
    wire [SHADE_NFLAG-1:0] sh_x_rflags;
    reg               sh_start_valid;
    reg  [3:0]        sh_start_prog;
    reg  [CW-1:0]     sh_start_ctx;
    reg               x_valid, x_we;
    reg  [CW-1:0]     x_ctx;
    reg  [5:0]        x_reg;
    reg  [W-1:0]      x_wdata;

    // rt_shade's FP units (an rt_fpu, fields as rt_fpu_port.vh lays them out); the divider
    // also computes inv_spp = 1 / spp at the start of a frame (no program runs then): it takes
    // the frame unit's request, and rt_shade sees it neither ready nor returning a result
    wire [4*(2*W+3+8)-1:0] sh_fq;
    wire [4*(W+2+8)-1:0]   fu_fr;
    wire [3:0]     q_v, q_sub, q_rr, r_rdy, r_rv;
    wire [4*W-1:0] q_a, q_b, r_y;
    wire [31:0]    q_tag, r_tag;
    reg            init_q;                // inv_spp being computed
    reg            init_sent_q;
    reg  [W-1:0]   invspp_q;
    reg  [W-1:0]   spp_f;
    reg  [3:0]     fq_v, fq_rr;
    reg  [4*W-1:0] fq_a, fq_b;
    reg  [31:0]    fq_tag;
    assign {q_tag, q_rr, q_sub, q_b, q_a, q_v} = sh_fq;
    assign {r_tag, r_y, r_rv, r_rdy} = fu_fr;
    always @* begin
        {fq_tag, fq_rr, fq_b, fq_a, fq_v} = {q_tag, q_rr, q_b, q_a, q_v};
        if (init_q) begin
            fq_v[FP_DIV]          = !init_sent_q;
            fq_a[FP_DIV*W +: W]   = ONE;
            fq_b[FP_DIV*W +: W]   = spp_f;
            fq_tag[FP_DIV*8 +: 8] = 8'd0;
            fq_rr[FP_DIV]         = 1'b1;
        end
    end
    wire [3:0]   div_init = {3'b000, init_q} << FP_DIV;
    wire [4*(2*W+3+8)-1:0] fu_fq = {fq_tag, fq_rr, q_sub, fq_b, fq_a, fq_v};
    wire [4*(W+2+8)-1:0]   sh_fr = {r_tag, r_y, r_rv & ~div_init, r_rdy & ~div_init};
    wire         div_v  = fq_v[FP_DIV];
    wire         div_r  = r_rdy[FP_DIV];
    wire         div_rv = r_rv[FP_DIV];
    wire [W-1:0] div_y  = r_y[FP_DIV*W +: W];

    rt_shade #(.EXP_W(EXP_W), .MAN_W(MAN_W), .N_CTX(N_PATH), .N_THR(2), .ROW_W(SHADE_ROW_W),
               .NROWS(SHADE_NROWS), .NPROG(SHADE_NPROG), .NFLAG(SHADE_NFLAG),
               .PROG(SHADE_PROG), .ENTRY(SHADE_ENTRY), .WRITTEN(SHADE_WRITTEN)) u_shade (
        .clk(clk), .rst(rst || go_i),
        .start_valid_i(sh_start_valid), .start_ready_o(sh_start_ready),
        .start_prog_i(sh_start_prog), .start_ctx_i(sh_start_ctx),
        .done_o(sh_done), .done_ctx_o(sh_done_ctx), .ulp_shift_i(f_ulp),
        .src_en_o(sh_src_en), .src_addr_o(sh_src_addr), .src_ctx_o(sh_src_ctx),
        .src_data_i(sh_src_data),
        .x_valid_i(x_valid), .x_ready_o(sh_x_ready), .x_we_i(x_we), .x_ctx_i(x_ctx),
        .x_reg_i(x_reg), .x_wdata_i(x_wdata), .x_rvalid_o(sh_x_rvalid),
        .x_rdata_o(sh_x_rdata), .x_rflags_o(sh_x_rflags),
        .fq_o(sh_fq), .fr_i(sh_fr));
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
              .DIV_BITS(1), .UNITS(4), .TAG_W(8), .DTAG_W(8)) u_fpu (
        .clk(clk), .rst(rst || go_i), .fq_i(fu_fq), .fr_o(fu_fr));

    // spp as a float (exact: spp <= 256)
    integer sk, sp;
    reg [31:0] spp_e;
    always @* begin
        sp = 0;
        for (sk = 0; sk < 9; sk = sk + 1)
            if (f_spp[sk]) sp = sk;
        spp_f = {W{1'b0}};
        spp_e = BIAS + sp;
        spp_f[W-2:MAN_W] = spp_e[EXP_W-1:0];
        for (sk = 0; sk < 8; sk = sk + 1)
            if (sk < sp && MAN_W - sp + sk >= 0)
                spp_f[MAN_W - sp + sk] = f_spp[sk];
    end

    // source port: the FRAME registers and the running context's light (a cycle later)
    reg          src_light_q;
    reg  [W-1:0] src_frame_q;
    reg  [3:0]   src_lword;
    reg          src_is_light;
    reg  [W-1:0] src_frame;
    always @* begin
        src_is_light = 1'b1;
        src_frame    = {W{1'b0}};
        src_lword    = 4'd0;
        case (sh_src_addr)
            SH_SRC_AMBR:   begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_AMBIENT_R); end
            SH_SRC_AMBG:   begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_AMBIENT_G); end
            SH_SRC_AMBB:   begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_AMBIENT_B); end
            SH_SRC_BGR:    begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_BG_R); end
            SH_SRC_BGG:    begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_BG_G); end
            SH_SRC_BGB:    begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_BG_B); end
            SH_SRC_OFFLO:  begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_OFF_LO); end
            SH_SRC_OFFHI:  begin src_is_light = 1'b0; src_frame = cf(FRAME_REQ_OFF_OFF_HI); end
            SH_SRC_INVSPP: begin src_is_light = 1'b0; src_frame = invspp_q; end
            SH_SRC_C00X:   begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_C00_X); end
            SH_SRC_C00Y:   begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_C00_Y); end
            SH_SRC_C00Z:   begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_C00_Z); end
            SH_SRC_DUX:    begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_DU_X); end
            SH_SRC_DUY:    begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_DU_Y); end
            SH_SRC_DUZ:    begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_DU_Z); end
            SH_SRC_DVX:    begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_DV_X); end
            SH_SRC_DVY:    begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_DV_Y); end
            SH_SRC_DVZ:    begin src_is_light = 1'b0; src_frame = cf(CB + CAMERA_OFF_DV_Z); end
            SH_SRC_LPOSX:  src_lword = wordof(LIGHT_OFF_POS_X);
            SH_SRC_LPOSY:  src_lword = wordof(LIGHT_OFF_POS_Y);
            SH_SRC_LPOSZ:  src_lword = wordof(LIGHT_OFF_POS_Z);
            SH_SRC_LDIRX:  src_lword = wordof(LIGHT_OFF_DIR_X);
            SH_SRC_LDIRY:  src_lword = wordof(LIGHT_OFF_DIR_Y);
            SH_SRC_LDIRZ:  src_lword = wordof(LIGHT_OFF_DIR_Z);
            SH_SRC_LCOLR:  src_lword = wordof(LIGHT_OFF_COL_R);
            SH_SRC_LCOLG:  src_lword = wordof(LIGHT_OFF_COL_G);
            SH_SRC_LCOLB:  src_lword = wordof(LIGHT_OFF_COL_B);
            SH_SRC_LINT:   src_lword = wordof(LIGHT_OFF_INTENSITY);
            SH_SRC_LCOSO:  src_lword = wordof(LIGHT_OFF_COS_OUTER);
            SH_SRC_LINVC:  src_lword = wordof(LIGHT_OFF_INV_CONE);
            default:       begin src_is_light = 1'b0; src_frame = {W{1'b0}}; end
        endcase
        lt_en    = sh_src_en && src_is_light;
        lt_light = c_light[sh_src_ctx];
        lt_word  = src_lword;
        sh_src_data = src_light_q ? lt_data[W-1:0] : src_frame_q;
    end
    always @(posedge clk) begin
        if (sh_src_en) begin
            src_light_q <= src_is_light;
            src_frame_q <= src_frame;
        end
    end

    // ------------------------------------------------------------------ raygen
    reg               rg_req_valid;
    wire              rg_req_ready, rg_ray_valid;
    wire              rg_ray_ready;
    wire [W-1:0]      rg_dx, rg_dy, rg_dz;
    wire [CW-1:0]     rg_tag;
    reg  [31:0]       rg_pix;
    reg  [15:0]       rg_x, rg_y;
    reg  [8:0]        rg_smp;
    reg  [CW-1:0]     rg_ctx;
    wire [2*(2*W+3+4)-1:0] rg_fq;         // its own adder and multiplier (4-bit tags)
    wire [2*(W+2+4)-1:0]   rg_fr;
    rt_raygen #(.EXP_W(EXP_W), .MAN_W(MAN_W), .X_W(XW), .Y_W(YW), .TAG_W(CW)) u_raygen (
        .clk(clk), .rst(rst || go_i),
        .seed_i(f_seed), .jitter_i((f_flags & FRAME_FLAG_JITTER) != 8'h00),
        .c00_x_i(cf(CB + CAMERA_OFF_C00_X)), .c00_y_i(cf(CB + CAMERA_OFF_C00_Y)),
        .c00_z_i(cf(CB + CAMERA_OFF_C00_Z)), .du_x_i(cf(CB + CAMERA_OFF_DU_X)),
        .du_y_i(cf(CB + CAMERA_OFF_DU_Y)), .du_z_i(cf(CB + CAMERA_OFF_DU_Z)),
        .dv_x_i(cf(CB + CAMERA_OFF_DV_X)), .dv_y_i(cf(CB + CAMERA_OFF_DV_Y)),
        .dv_z_i(cf(CB + CAMERA_OFF_DV_Z)),
        .req_valid_i(rg_req_valid), .req_ready_o(rg_req_ready), .req_pix_i(rg_pix),
        .req_x_i(rg_x[XW-1:0]), .req_y_i(rg_y[YW-1:0]), .req_sample_i({7'd0, rg_smp}),
        .req_tag_i(rg_ctx),
        .ray_valid_o(rg_ray_valid), .ray_ready_i(rg_ray_ready), .ray_d_x_o(rg_dx),
        .ray_d_y_o(rg_dy), .ray_d_z_o(rg_dz), .ray_tag_o(rg_tag),
        .fq_o(rg_fq), .fr_i(rg_fr)
    );
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
              .UNITS(2), .TAG_W(4)) u_rg_fpu (
        .clk(clk), .rst(rst || go_i), .fq_i(rg_fq), .fr_o(rg_fr));

    // ------------------------------------------------------------------ hit FIFO
    // at most one ray per context is out: N_PATH entries never fill, so the core never waits
    wire [HF_W-1:0] hf_in, hf_out;
    wire            hf_valid;
    wire            hf_ready;
    wire [$clog2(N_PATH):0] hf_count;
    assign hf_in = {hit_rec_i, hit_data_i[8*HIT_OFF_V +: W], hit_data_i[8*HIT_OFF_U +: W],
                    hit_data_i[8*HIT_OFF_FLAGS],
                    hit_data_i[8*HIT_OFF_ID + CW +: EPW], hit_data_i[8*HIT_OFF_ID +: CW]};
    sync_fifo #(.WIDTH(HF_W), .DEPTH(N_PATH)) u_hits (
        .clk(clk), .rst(rst), .in_valid_i(hit_valid_i), .in_ready_o(hit_ready_o),
        .in_data_i(hf_in), .out_valid_o(hf_valid), .out_ready_i(hf_ready),
        .out_data_o(hf_out), .count_o(hf_count)
    );
    wire [CW-1:0]  h_ctx  = hf_out[0 +: CW];
    wire [EPW-1:0] h_ep   = hf_out[CW +: EPW];
    wire           h_hit  = hf_out[CW + EPW];
    wire [W-1:0]   h_u    = hf_out[CW + EPW + 1 +: W];
    wire [W-1:0]   h_v    = hf_out[CW + EPW + 1 + W +: W];
    wire [TIW-1:0] h_rec  = hf_out[CW + EPW + 1 + 2 * W +: TIW];

    // ------------------------------------------------------------------ sRGB
    reg          sr_in_valid;
    wire         sr_in_ready, sr_out_valid;
    wire [7:0]   sr_code;
    wire [1:0]   sr_tag;
    reg  [W-1:0] sr_y;
    reg  [1:0]   sr_in_tag;
    rt_srgb #(.EXP_W(EXP_W), .MAN_W(MAN_W), .FRAC(SRGB_FRAC), .BINADES(SRGB_BINADES),
              .TABLE(SRGB_TABLE), .TAG_W(2)) u_srgb (
        .clk(clk), .rst(rst), .in_valid_i(sr_in_valid), .in_ready_o(sr_in_ready),
        .in_y_i(sr_y), .in_tag_i(sr_in_tag), .out_valid_o(sr_out_valid),
        .out_ready_i(1'b1), .out_code_o(sr_code), .out_tag_o(sr_tag)
    );

    // ------------------------------------------------------------------ registers of a record
    // The registers the dispatcher loads a record, a material and reads a shadow ray through:
    // the generated header's packed tables (rtunit.model.frame RECORD_REGS, MATERIAL_REGS,
    // SHADOW_REGS, the golden model's own maps), 6 bits a word, word 0 in the low bits.
    localparam [71:0] REC_REGS = (INTERSECTOR == 1) ? SH_REC_REGS_WT : SH_REC_REGS_MT;
    // word k (0..11) of a triangle record -> the register HIT reads it into
    function [5:0] rec_reg;
        input [3:0] k;
        rec_reg = REC_REGS[6 * ((k > 4'd11) ? 4'd11 : k) +: 6];
    endfunction
    // material word k (0..5: base r g b, emis r g b) -> its register, and its word in the record
    function [5:0] mat_reg;
        input [2:0] k;
        mat_reg = SH_MAT_REGS[6 * ((k > 3'd5) ? 3'd5 : k) +: 6];
    endfunction
    function [2:0] mat_word;
        input [2:0] k;
        mat_word = SH_MAT_WORDS[3 * ((k > 3'd5) ? 3'd5 : k) +: 3];
    endfunction
    // shadow ray word k (0..5: q x y z, l x y z) -> its register
    function [5:0] sray_reg;
        input [2:0] k;
        sray_reg = SH_SRAY_REGS[6 * ((k > 3'd5) ? 3'd5 : k) +: 6];
    endfunction
    function [3:0] light_prog;
        input [1:0] code;
        case (code)
            2'd0: light_prog = SH_PROG_LIGHT_POINT;
            2'd1: light_prog = SH_PROG_LIGHT_SPOT;
            default: light_prog = SH_PROG_LIGHT_DIR;
        endcase
    endfunction

    // ------------------------------------------------------------------ the dispatcher
    localparam [4:0] D_IDLE   = 5'd0,
                     D_INIT   = 5'd1,   // inv_spp = 1 / spp on the divider
                     D_ACC    = 5'd2,   // new pixel: acc r g b = +0
                     D_DWR    = 5'd3,   // generated direction -> d x y z
                     D_RAY    = 5'd4,   // a ray into the ray register
                     D_HUV    = 5'd5,   // primary hit: u, v
                     D_TREQ   = 5'd6,   // record word k: request
                     D_TWAIT  = 5'd7,   //   ... response
                     D_TWR    = 5'd8,   //   ... into its register
                     D_TMAT   = 5'd9,   // material index of the record
                     D_MREQ   = 5'd10,  // material word k: read
                     D_MWR    = 5'd11,  //   ... into its register
                     D_START  = 5'd12,  // start program st_prog on ctx
                     D_NEXTL  = 5'd13,  // the next light, or ACCUM
                     D_QRD    = 5'd14,  // after a light: read q, l (and the cast flag)
                     D_QWAIT  = 5'd15,
                     D_YRD    = 5'd16,  // after FINISH: y r g b -> sRGB
                     D_YWAIT  = 5'd17,
                     D_PIX    = 5'd18,  // the pixel to the line buffer
                     D_TMW    = 5'd19,  // (the TMAT read)
                     D_MWT    = 5'd20;  // (the material read)
    reg [4:0]     d_q;
    reg [CW-1:0]  dc_q;                 // the context being served
    reg [3:0]     k_q;                  // step within a sequence
    reg [3:0]     st_prog_q;
    reg [W-1:0]   wv_q [0:5];           // values to write / read back (d, q l)
    reg [W-1:0]   hu_q, hv_q;
    reg [TIW-1:0] hrec_q;
    reg [7:0]     hmat_q;
    reg           shadow_q;             // the ray to send is a shadow ray / a light is done
    reg [23:0]    rgb_q;
    reg [2:0]     ncodes_q;
    reg [EPW-1:0] epoch_q;
    reg           active_q;             // pixels left to assign
    reg [15:0]    nx_q, ny_q;           // next pixel to assign
    reg [31:0]    npix_q;
    reg [2:0]     light_dir_q;          // directional light (tmax inf) of the shadow ray
    // ray register
    reg                  ray_valid_q;
    reg [`RT_RAY_W-1:0]  ray_q;
    reg                  prim_pulse_q, shadow_pulse_q;
    reg                  pix_valid_q;
    reg [15:0]           pix_x_q, pix_y_q;

    assign ray_valid_o    = ray_valid_q;
    assign ray_data_o     = ray_q;
    assign fray_primary_o = prim_pulse_q;
    assign fray_shadow_o  = shadow_pulse_q;
    assign pix_valid_o    = pix_valid_q;
    assign pix_x_o        = pix_x_q;
    assign pix_y_o        = pix_y_q;
    assign pix_rgb_o      = rgb_q;
    assign trq_valid_o    = (d_q == D_TREQ);
    localparam [31:0] TW_32 = TRI_WORDS;
    localparam [TRI_AW-1:0] TW_A = TW_32[TRI_AW-1:0];
    assign trq_addr_o     = {{(TRI_AW-TIW){1'b0}}, hrec_q} * TW_A + {{(TRI_AW-4){1'b0}}, k_q};

    // which context to serve
    reg [CW-1:0] pick_done, pick_gen, pick_free;
    reg          any_done, any_gen, any_free;
    integer      pi;
    always @* begin
        pick_done = {CW{1'b0}}; pick_gen = {CW{1'b0}}; pick_free = {CW{1'b0}};
        any_done = 1'b0; any_gen = 1'b0; any_free = 1'b0;
        for (pi = N_PATH - 1; pi >= 0; pi = pi - 1) begin
            if (done_pend_q[pi]) begin any_done = 1'b1; pick_done = pi[CW-1:0]; end
            if (c_st[pi] == C_GEN) begin any_gen = 1'b1; pick_gen = pi[CW-1:0]; end
            if (c_st[pi] == C_FREE) begin any_free = 1'b1; pick_free = pi[CW-1:0]; end
        end
    end
    wire stale_hit = hf_valid && (h_ep != epoch_q);
    wire [3:0] rflags4 = {{(4-SHADE_NFLAG){1'b0}}, sh_x_rflags};   // (SHADE_NFLAG <= 4)
    // the dispatcher takes a hit / a generated direction in D_IDLE (the branches below)
    assign hf_ready     = (d_q == D_IDLE) && !any_done && hf_valid;
    assign rg_ray_ready = (d_q == D_IDLE) && !any_done && !hf_valid && rg_ray_valid &&
                          !ray_valid_q;
    wire can_new   = active_q && any_free && !init_q && (ny_q < row_limit_i);

    // ray word assembly
    function [`RT_RAY_W-1:0] mk_ray;
        input [W-1:0] ox, oy, oz, dx, dy, dz, tmax;
        input [31:0]  id;
        input         any;
        reg [`RT_RAY_W-1:0] r;
        begin
            r = {`RT_RAY_W{1'b0}};
            r[8*RAY_OFF_OX +: W] = ox;
            r[8*RAY_OFF_OY +: W] = oy;
            r[8*RAY_OFF_OZ +: W] = oz;
            r[8*RAY_OFF_DX +: W] = dx;
            r[8*RAY_OFF_DY +: W] = dy;
            r[8*RAY_OFF_DZ +: W] = dz;
            r[8*RAY_OFF_TMAX +: W] = tmax;
            r[8*RAY_OFF_ID +: 32] = id;
            r[8*RAY_OFF_FLAGS +: 8] = any ? RAY_FLAG_ANY_HIT : 8'h00;
            mk_ray = r;
        end
    endfunction
    wire [31:0] ray_id = {1'b1, {(31-CW-EPW){1'b0}}, epoch_q, dc_q};

    integer ci;
    always @(posedge clk) begin
        if (rst || go_i) begin
            d_q            <= go_i ? D_INIT : D_IDLE;
            init_q         <= go_i;
            init_sent_q    <= 1'b0;
            active_q       <= go_i;
            nx_q           <= 16'd0;
            ny_q           <= 16'd0;
            npix_q         <= 32'd0;
            done_pend_q    <= {N_PATH{1'b0}};
            // a ray the core may be tracing (it reads it in place) stays until taken; its
            // result is an earlier epoch's and dropped
            if (rst) ray_valid_q <= 1'b0;
            rg_req_valid   <= 1'b0;
            sh_start_valid <= 1'b0;
            x_valid        <= 1'b0;
            mt_en_q        <= 1'b0;
            tm_en_q        <= 1'b0;
            sr_in_valid    <= 1'b0;
            pix_valid_q    <= 1'b0;
            prim_pulse_q   <= 1'b0;
            shadow_pulse_q <= 1'b0;
            k_q            <= 4'd0;
            if (rst) epoch_q <= {EPW{1'b0}};
            else     epoch_q <= epoch_q + 1'b1;
            for (ci = 0; ci < N_PATH; ci = ci + 1)
                c_st[ci] <= C_FREE;
        end else begin
            prim_pulse_q   <= 1'b0;
            shadow_pulse_q <= 1'b0;
            mt_en_q        <= 1'b0;
            tm_en_q        <= 1'b0;
            sr_in_valid    <= 1'b0;
            if (sh_done)
                done_pend_q[sh_done_ctx] <= 1'b1;
            if (ray_valid_q && ray_ready_i)
                ray_valid_q <= 1'b0;
            if (rg_req_valid && rg_req_ready)
                rg_req_valid <= 1'b0;
            if (pix_valid_q && pix_ready_i)
                pix_valid_q <= 1'b0;
            // the register port: one access at a time (x_valid until x_ready)
            if (x_valid && sh_x_ready)
                x_valid <= 1'b0;
            if (sh_start_valid && sh_start_ready)
                sh_start_valid <= 1'b0;
            // sRGB codes come back in r g b order
            if (sr_out_valid) begin
                rgb_q[8*sr_tag +: 8] <= sr_code;
                ncodes_q <= ncodes_q + 3'd1;
            end
            case (d_q)
                D_INIT: begin
                    if (div_v && div_r)
                        init_sent_q <= 1'b1;
                    if (div_rv) begin
                        invspp_q <= div_y;
                        init_q   <= 1'b0;
                        d_q      <= D_IDLE;
                    end
                end
                D_IDLE: begin
                    k_q <= 4'd0;
                    if (any_done) begin
                        dc_q <= pick_done;
                        done_pend_q[pick_done] <= 1'b0;
                        // what follows the program that ended
                        case (c_prog[pick_done])
                            SH_PROG_HIT_MT, SH_PROG_HIT_WT: begin
                                c_light[pick_done] <= 3'd0;
                                d_q <= D_NEXTL;
                                shadow_q <= 1'b0;       // (D_NEXTL: light 0 first)
                            end
                            SH_PROG_MISS: begin
                                st_prog_q <= SH_PROG_ACCUM;
                                d_q <= D_START;
                            end
                            SH_PROG_LIGHT_POINT, SH_PROG_LIGHT_SPOT, SH_PROG_LIGHT_DIR: begin
                                light_dir_q <= {1'b0, kinds[2*c_light[pick_done] +: 2]};
                                d_q <= D_QRD;
                            end
                            SH_PROG_SHADOW_LIT: begin
                                shadow_q <= 1'b1;
                                d_q <= D_NEXTL;
                            end
                            SH_PROG_ACCUM: begin
                                if ({7'd0, c_smp[pick_done]} + 16'd1 < f_spp) begin
                                    c_smp[pick_done] <= c_smp[pick_done] + 9'd1;
                                    c_st[pick_done]  <= C_GEN;
                                    d_q <= D_IDLE;
                                end else begin
                                    st_prog_q <= SH_PROG_FINISH;
                                    d_q <= D_START;
                                end
                            end
                            default: begin          // FINISH
                                ncodes_q <= 3'd0;
                                d_q <= D_YRD;
                            end
                        endcase
                    end else if (hf_valid) begin    // (taken now: hf_ready)
                        if (!stale_hit) begin
                            dc_q   <= h_ctx;
                            hu_q   <= h_u;
                            hv_q   <= h_v;
                            hrec_q <= h_rec;
                            if (c_st[h_ctx] == C_SHADOW) begin
                                if (h_hit) begin            // occluded: nothing added
                                    shadow_q <= 1'b1;
                                    d_q <= D_NEXTL;
                                end else begin
                                    st_prog_q <= SH_PROG_SHADOW_LIT;
                                    d_q <= D_START;
                                end
                            end else if (h_hit) begin
                                d_q <= D_HUV;
                            end else begin
                                st_prog_q <= SH_PROG_MISS;
                                d_q <= D_START;
                            end
                        end
                    end else if (rg_ray_valid && !ray_valid_q) begin   // (taken now)
                        dc_q   <= rg_tag;
                        wv_q[0] <= rg_dx;
                        wv_q[1] <= rg_dy;
                        wv_q[2] <= rg_dz;
                        d_q    <= D_DWR;
                    end else if (any_gen && !rg_req_valid && rg_req_ready) begin
                        rg_req_valid <= 1'b1;
                        rg_pix <= c_pix[pick_gen];
                        rg_x   <= c_x[pick_gen];
                        rg_y   <= c_y[pick_gen];
                        rg_smp <= c_smp[pick_gen];
                        rg_ctx <= pick_gen;
                        c_st[pick_gen] <= C_GENW;
                    end else if (can_new) begin
                        dc_q <= pick_free;
                        c_x[pick_free]   <= nx_q;
                        c_y[pick_free]   <= ny_q;
                        c_pix[pick_free] <= npix_q;
                        c_smp[pick_free] <= 9'd0;
                        c_st[pick_free]  <= C_SHADE;     // (busy: not free)
                        npix_q <= npix_q + 32'd1;
                        if (nx_q + 16'd1 == f_w) begin
                            nx_q <= 16'd0;
                            ny_q <= ny_q + 16'd1;
                            if (ny_q + 16'd1 == f_h)
                                active_q <= 1'b0;
                        end else begin
                            nx_q <= nx_q + 16'd1;
                        end
                        d_q <= D_ACC;
                    end
                end
                D_ACC: begin                        // acc r g b = +0
                    if (!x_valid || sh_x_ready) begin
                        if (k_q == 4'd3) begin
                            if (!x_valid || sh_x_ready) begin
                                c_st[dc_q] <= C_GEN;
                                d_q <= D_IDLE;
                            end
                        end else begin
                            x_valid <= 1'b1;
                            x_we    <= 1'b1;
                            x_ctx   <= dc_q;
                            x_reg   <= (k_q == 4'd0) ? SH_REG_ACCR[5:0] :
                                       (k_q == 4'd1) ? SH_REG_ACCG[5:0] : SH_REG_ACCB[5:0];
                            x_wdata <= {W{1'b0}};
                            k_q     <= k_q + 4'd1;
                        end
                    end
                end
                D_DWR: begin                        // d x y z, then the primary ray
                    if (!x_valid || sh_x_ready) begin
                        if (k_q == 4'd3) begin
                            shadow_q <= 1'b0;
                            d_q <= D_RAY;
                        end else begin
                            x_valid <= 1'b1;
                            x_we    <= 1'b1;
                            x_ctx   <= dc_q;
                            x_reg   <= (k_q == 4'd0) ? SH_REG_DX[5:0] :
                                       (k_q == 4'd1) ? SH_REG_DY[5:0] : SH_REG_DZ[5:0];
                            x_wdata <= wv_q[k_q[2:0]];
                            k_q     <= k_q + 4'd1;
                        end
                    end
                end
                D_RAY: begin
                    if (!ray_valid_q && !x_valid) begin
                        ray_valid_q <= 1'b1;
                        if (shadow_q) begin
                            ray_q <= mk_ray(wv_q[0], wv_q[1], wv_q[2], wv_q[3], wv_q[4], wv_q[5],
                                            (light_dir_q == 3'd2) ? PINF : ONE, ray_id, 1'b1);
                            c_st[dc_q] <= C_SHADOW;
                            shadow_pulse_q <= 1'b1;
                        end else begin
                            ray_q <= mk_ray(cf(CB + CAMERA_OFF_EYE_X), cf(CB + CAMERA_OFF_EYE_Y),
                                            cf(CB + CAMERA_OFF_EYE_Z), wv_q[0], wv_q[1], wv_q[2],
                                            PINF, ray_id, 1'b0);
                            c_st[dc_q] <= C_TRACE;
                            prim_pulse_q <= 1'b1;
                        end
                        d_q <= D_IDLE;
                    end
                end
                D_HUV: begin                        // u, v
                    if (!x_valid || sh_x_ready) begin
                        if (k_q == 4'd2) begin
                            k_q <= 4'd0;
                            d_q <= D_TREQ;
                        end else begin
                            x_valid <= 1'b1;
                            x_we    <= 1'b1;
                            x_ctx   <= dc_q;
                            x_reg   <= (k_q == 4'd0) ? SH_REG_U[5:0] : SH_REG_V[5:0];
                            x_wdata <= (k_q == 4'd0) ? hu_q : hv_q;
                            k_q     <= k_q + 4'd1;
                        end
                    end
                end
                D_TREQ: begin
                    if (trq_ready_i)
                        d_q <= D_TWAIT;
                end
                D_TWAIT: begin
                    if (trs_valid_i) begin
                        wv_q[0] <= trs_data_i[W-1:0];
                        d_q <= D_TWR;
                    end
                end
                D_TWR: begin
                    if (!x_valid || sh_x_ready) begin
                        x_valid <= 1'b1;
                        x_we    <= 1'b1;
                        x_ctx   <= dc_q;
                        x_reg   <= rec_reg(k_q);
                        x_wdata <= wv_q[0];
                        if (k_q == 4'd11) begin
                            k_q <= 4'd0;
                            tm_en_q  <= 1'b1;
                            tm_rec_q <= hrec_q;
                            d_q <= D_TMAT;
                        end else begin
                            k_q <= k_q + 4'd1;
                            d_q <= D_TREQ;
                        end
                    end
                end
                D_TMAT: begin                       // the table reads in this cycle
                    d_q <= D_TMW;
                end
                D_TMW: begin                        // tm_mat valid in this cycle
                    hmat_q <= tm_mat;
                    d_q <= D_MREQ;
                    k_q <= 4'd0;
                end
                D_MREQ: begin
                    if (!x_valid || sh_x_ready) begin
                        if (k_q == 4'd6) begin
                            st_prog_q <= (INTERSECTOR == 1) ? SH_PROG_HIT_WT : SH_PROG_HIT_MT;
                            d_q <= D_START;
                        end else begin
                            mt_en_q    <= 1'b1;
                            mt_index_q <= hmat_q;
                            mt_word_q  <= mat_word(k_q[2:0]);
                            d_q <= D_MWT;
                        end
                    end
                end
                D_MWT: begin                        // the table reads in this cycle
                    d_q <= D_MWR;
                end
                D_MWR: begin                        // mt_data valid in this cycle
                    x_valid <= 1'b1;
                    x_we    <= 1'b1;
                    x_ctx   <= dc_q;
                    x_reg   <= mat_reg(k_q[2:0]);
                    x_wdata <= mt_data[W-1:0];
                    k_q     <= k_q + 4'd1;
                    d_q     <= D_MREQ;
                end
                D_START: begin
                    if (!x_valid && !sh_start_valid) begin
                        sh_start_valid <= 1'b1;
                        sh_start_prog  <= st_prog_q;
                        sh_start_ctx   <= dc_q;
                        c_prog[dc_q]   <= st_prog_q;
                        c_st[dc_q]     <= C_SHADE;
                        d_q <= D_IDLE;
                    end
                end
                D_NEXTL: begin
                    // shadow_q: a light was done (move on), else after HIT: light 0
                    if (shadow_q && {5'd0, c_light[dc_q]} + 8'd1 < f_nl) begin
                        c_light[dc_q] <= c_light[dc_q] + 3'd1;
                        st_prog_q <= light_prog(kinds[2*(c_light[dc_q] + 3'd1) +: 2]);
                        d_q <= D_START;
                    end else if (!shadow_q && f_nl != 8'd0) begin
                        st_prog_q <= light_prog(kinds[2*c_light[dc_q] +: 2]);
                        d_q <= D_START;
                    end else begin
                        st_prog_q <= SH_PROG_ACCUM;
                        d_q <= D_START;
                    end
                end
                D_QRD: begin                        // read q x y z, l x y z (+ flags)
                    if (!x_valid) begin
                        x_valid  <= 1'b1;
                        x_we     <= 1'b0;
                        x_ctx    <= dc_q;
                        x_reg    <= sray_reg(k_q[2:0]);
                        d_q      <= D_QWAIT;
                    end
                end
                D_QWAIT: begin
                    if (sh_x_rvalid) begin
                        wv_q[k_q[2:0]] <= sh_x_rdata;
                        if (k_q == 4'd0 && !rflags4[SH_FLAG_CAST]) begin
                            shadow_q <= 1'b1;       // no shadow ray: the next light
                            d_q <= D_NEXTL;
                        end else if (k_q == 4'd5) begin
                            shadow_q <= 1'b1;
                            d_q <= D_RAY;
                        end else begin
                            k_q <= k_q + 4'd1;
                            d_q <= D_QRD;
                        end
                    end
                end
                D_YRD: begin                        // read y r g b into the sRGB table
                    if (!x_valid) begin
                        x_valid <= 1'b1;
                        x_we    <= 1'b0;
                        x_ctx   <= dc_q;
                        x_reg   <= (k_q == 4'd0) ? SH_REG_YR[5:0] :
                                   (k_q == 4'd1) ? SH_REG_YG[5:0] : SH_REG_YB[5:0];
                        d_q     <= D_YWAIT;
                    end
                end
                D_YWAIT: begin
                    if (sh_x_rvalid) begin
                        sr_in_valid <= 1'b1;
                        sr_y        <= sh_x_rdata;
                        sr_in_tag   <= k_q[1:0];
                        if (k_q == 4'd2) begin
                            d_q <= D_PIX;
                        end else begin
                            k_q <= k_q + 4'd1;
                            d_q <= D_YRD;
                        end
                    end
                end
                D_PIX: begin
                    if (ncodes_q == 3'd3 && !pix_valid_q) begin
                        pix_valid_q <= 1'b1;
                        pix_x_q     <= c_x[dc_q];
                        pix_y_q     <= c_y[dc_q];
                        c_st[dc_q]  <= C_FREE;
                        d_q <= D_IDLE;
                    end
                end
                default: d_q <= D_IDLE;
            endcase
        end
    end

    // busy: a context works, a ray or hit is in flight, a pixel waits
    reg any_busy;
    integer bi;
    always @* begin
        any_busy = 1'b0;
        for (bi = 0; bi < N_PATH; bi = bi + 1)
            if (c_st[bi] != C_FREE) any_busy = 1'b1;
    end
    assign busy_o = any_busy || ray_valid_q || hf_valid || pix_valid_q || (d_q != D_IDLE) ||
                    (active_q && !init_q && ny_q < row_limit_i);

    // verilator lint_off UNUSEDSIGNAL
    wire unused = &{1'b0, hf_count, hit_data_i, trs_data_i, lt_data, mt_data, sr_in_ready,
                    spp_e, rg_x, rg_y};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
