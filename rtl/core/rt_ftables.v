`default_nettype none
// rt_ftables: the frame unit's tables (docs/protocol.md "Frames on the chip", docs/frame.md
// "Blocks"): MEM LIGHT (MAX_LIGHTS x LIGHT_WORDS words), MEM MAT (MAX_MATERIALS x MAT_WORDS)
// and MEM TMAT (one material byte per triangle record, four per word), each a simple
// dual-port block RAM: written by cmd_exec, read by the frame unit on three ports, and read
// back for MEMCRC.
//
// Driving it:
//  * we_i with tbl_i (1 MAT, 2 LIGHT, 3 TMAT; cmd_exec's mem_tbl_o), addr_i (a word address
//    cmd_exec has range-checked) and wdata_i writes one word. A write to word LIGHT_OFF_KIND/4
//    of a light also sets that light's kind_o entry.
//  * mrd_i (cmd_exec's MEMCRC read): the read side reads table tbl_i at addr_i; crc_rdata_o
//    is the word a cycle later. The frame unit's ports must be idle while mrd_i is high (the
//    front end waits for the core and the frame unit to be idle before it reads).
//  * Light port: lt_en_i with lt_light_i (0..MAX_LIGHTS-1) and lt_word_i (0..LIGHT_WORDS-1):
//    lt_data_o is that word a cycle later (rt_shade's source port timing).
//  * Material port: mt_en_i with mt_index_i and mt_word_i (0..MAT_WORDS-1): mt_data_o a cycle
//    later; an index at or beyond n_mat_i reads material 0 (docs/protocol.md MEM_TMAT).
//  * TMAT port: tm_en_i with tm_rec_i (a triangle record): tm_mat_o (its material byte) a
//    cycle later.
//  * kind_o: per light, the program its kind selects: 0 point, 1 spot, 2 directional, 3 a kind
//    with no program (the light's kind word as last written; zero after reset).
// Every output holds its value until the next read of its port.
module rt_ftables #(
    parameter integer TRI_CAP = 1024,   // triangle records, >= 5 (TMAT: (TRI_CAP+3)/4 words)
    parameter integer MAX_LIGHTS = 8,   // FRAME_MAX_LIGHTS
    parameter integer MAX_MATERIALS = 256,  // FRAME_MAX_MATERIALS
    parameter integer TIW = (TRI_CAP > 1) ? $clog2(TRI_CAP) : 1   // record index bits
) (
    input  wire                    clk,
    input  wire                    rst,
    // writes and MEMCRC reads (cmd_exec)
    input  wire                    we_i,
    input  wire [1:0]              tbl_i,
    input  wire [31:0]             addr_i,
    input  wire [31:0]             wdata_i,
    input  wire                    mrd_i,
    output wire [31:0]             crc_rdata_o,
    // light port
    input  wire                    lt_en_i,
    input  wire [$clog2(MAX_LIGHTS)-1:0] lt_light_i,
    input  wire [3:0]              lt_word_i,
    output wire [31:0]             lt_data_o,
    output wire [2*MAX_LIGHTS-1:0] kind_o,
    // material port
    input  wire                    mt_en_i,
    input  wire [7:0]              mt_index_i,
    input  wire [2:0]              mt_word_i,
    input  wire [15:0]             n_mat_i,
    output wire [31:0]             mt_data_o,
    // TMAT port
    input  wire                    tm_en_i,
    input  wire [TIW-1:0]          tm_rec_i,
    output wire [7:0]              tm_mat_o
);
    // verilator lint_off UNUSEDPARAM
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
    // verilator lint_on UNUSEDPARAM

    localparam integer LW   = $clog2(MAX_LIGHTS);
    localparam integer LWDS = MAX_LIGHTS * LIGHT_WORDS;
    localparam integer MWDS = MAX_MATERIALS * MAT_WORDS;
    localparam integer TWDS = (TRI_CAP + 3) / 4;
    localparam integer LAW  = $clog2(LWDS);
    localparam integer MAW  = $clog2(MWDS);
    localparam integer TAW  = (TWDS > 1) ? $clog2(TWDS) : 1;
    localparam integer KIND_WORD = LIGHT_OFF_KIND / 4;

    generate
        if ((1 << LW) != MAX_LIGHTS || MAX_LIGHTS > 256 || MAX_MATERIALS != 256 ||
            LIGHT_WORDS != 16 || MAT_WORDS != 8 || TRI_CAP < 5 || TIW < 3 ||
            (1 << TIW) < TRI_CAP || TIW - 2 < TAW ||
            (LIGHT_OFF_KIND % 4) != 0) begin : g_bad
            rtunit_param_error_rt_ftables u_err ();
        end
    endgenerate

    reg [31:0] light_m [0:LWDS-1];
    reg [31:0] mat_m   [0:MWDS-1];
    reg [31:0] tmat_m  [0:TWDS-1];
    reg [31:0] lt_q, mt_q, tm_q;
    reg [1:0]  tm_byte_q;               // byte of tm_q the port's record is in
    reg [1:0]  crc_tbl_q;               // the table crc_rdata_o shows
    reg [2*MAX_LIGHTS-1:0] kind_q;

    // read addresses: MEMCRC's while mrd_i, else the ports'
    wire [7:0]     mt_idx  = ({8'd0, mt_index_i} < n_mat_i) ? mt_index_i : 8'd0;
    wire [LAW-1:0] l_raddr = mrd_i ? addr_i[LAW-1:0] : {lt_light_i, lt_word_i};
    wire [MAW-1:0] m_raddr = mrd_i ? addr_i[MAW-1:0] : {mt_idx, mt_word_i};
    wire [TIW-3:0] t_word  = tm_rec_i[TIW-1:2];       // the record's TMAT word
    wire [TAW-1:0] t_raddr = mrd_i ? addr_i[TAW-1:0] : t_word[TAW-1:0];
    wire           l_ren   = mrd_i || lt_en_i;
    wire           m_ren   = mrd_i || mt_en_i;
    wire           t_ren   = mrd_i || tm_en_i;

    always @(posedge clk) begin
        if (we_i && tbl_i == 2'd2) light_m[addr_i[LAW-1:0]] <= wdata_i;
        if (l_ren) lt_q <= light_m[l_raddr];
    end
    always @(posedge clk) begin
        if (we_i && tbl_i == 2'd1) mat_m[addr_i[MAW-1:0]] <= wdata_i;
        if (m_ren) mt_q <= mat_m[m_raddr];
    end
    always @(posedge clk) begin
        if (we_i && tbl_i == 2'd3) tmat_m[addr_i[TAW-1:0]] <= wdata_i;
        if (t_ren) tm_q <= tmat_m[t_raddr];
    end

    // light kinds, from the writes of each light's kind word
    wire [LW-1:0] w_light = addr_i[LAW-1:4];
    wire          w_kind  = we_i && (tbl_i == 2'd2) && (addr_i[3:0] == KIND_WORD[3:0]);
    wire [1:0]    w_code  = (wdata_i == {24'd0, LIGHT_POINT}) ? 2'd0 :
                            (wdata_i == {24'd0, LIGHT_SPOT}) ? 2'd1 :
                            (wdata_i == {24'd0, LIGHT_DIRECTIONAL}) ? 2'd2 : 2'd3;
    always @(posedge clk) begin
        if (rst) begin
            kind_q    <= {2*MAX_LIGHTS{1'b0}};
            tm_byte_q <= 2'd0;
            crc_tbl_q <= 2'd0;
        end else begin
            if (w_kind)
                kind_q[2*w_light +: 2] <= w_code;
            if (tm_en_i && !mrd_i)
                tm_byte_q <= tm_rec_i[1:0];
            if (mrd_i)
                crc_tbl_q <= tbl_i;
        end
    end

    // verilator lint_off UNUSEDSIGNAL
    wire unused_addr = &{1'b0, addr_i};   // (range-checked by cmd_exec; low bits used)
    // verilator lint_on UNUSEDSIGNAL
    assign lt_data_o   = lt_q;
    assign mt_data_o   = mt_q;
    assign tm_mat_o    = tm_q[8*tm_byte_q +: 8];
    assign kind_o      = kind_q;
    assign crc_rdata_o = (crc_tbl_q == 2'd1) ? mt_q : (crc_tbl_q == 2'd2) ? lt_q : tm_q;
endmodule
`default_nettype wire
