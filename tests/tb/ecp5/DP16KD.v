`default_nettype none
// DP16KD: behavioural model of the ECP5 18 Kbit true dual-port block RAM, for simulating
// synth_ecp5 netlists (tests/system/test_postsynth.py). Yosys's share/ecp5/cells_sim.v declares
// DP16KD only as a blackbox.
//
// Modelled: the configurations Yosys's memory mapping (lattice/brams_map_16kd.v) emits.
// Each port is clocked on CLKx (CLKxMUX "CLKx", or "INV" for the falling edge) and acts when
// CEx is high and CSx[2:0] equals CSDECODE_x: with WEx high it writes DIx[W-1:0], else reads.
// DATA_WIDTH_x (W) is 1, 2, 4, 9 or 18 (36: below): the word address is ADx[13:k] with k = log2(18 / W)
// rounded up (x18: ADx[13:4], x9: ADx[13:3], x4: ADx[13:2], x2: ADx[13:1], x1: ADx[13:0]); in
// x18 mode ADx[0] / ADx[1] enable the writes of bits [8:0] / [17:9]. The 1024 x 18 array holds
// an x9 word in lane ADx[3] of row ADx[13:4], narrower words in the 16 data bits (bits 0-7,
// 9-16) of a row. Reads are registered (REGMODE "NOREG": data on DOx[W-1:0] after the clock
// edge, upper DOx pins low); on a write DOx keeps its value (WRITEMODE "NORMAL"), shows the
// written word ("WRITETHROUGH") or the old one ("READBEFOREWRITE"). A read of a word the
// other port writes at the same edge returns the old word. RSTx clears DOx (RESETMODE "SYNC":
// at the clock edge, whatever CEx, and that edge's write is blocked; "ASYNC": at once) - as
// brams_16kd.txt describes the cell. INITVAL_00..3F give the initial rows, 16 per value, each
// in a 20-bit slot (bits [17:0] used); rows start at zero otherwise.
//
// DATA_WIDTH_A = DATA_WIDTH_B = 36 is the pseudo-dual-port x36 mode Yosys's PDPW16KD
// mapping emits for 32-bit memories: port A only writes, port B only reads, 512 words of 36
// bits at ADx[13:5] (ADA4 / ADB[4:0] unused). Word k is rows 2k (bits [17:0]) and 2k + 1
// (bits [35:18]), as the INITVAL slots hold it; the write data is {DIB, DIA}, written when
// CEA, CSA = CSDECODE_A and WEA, lane i (bits [9i+8:9i]) where ADA[i] is high (the byte
// enables ADA[3:0]); a read (CEB, CSB = CSDECODE_B) shows the word on {DOB, DOA}, the old
// one when port A writes it at that edge; RSTB clears {DOB, DOA} (RESETMODE as above). The
// mapping ties RSTA, WEB and OCEA low; they have no effect in this mode.
//
// Not modelled, rejected at elaboration: the output register (REGMODE "OUTREG"), ports of
// different widths other than a 9/18 pair, initial contents in x1/x2/x4 mode. OCEx, GSR,
// ASYNC_RESET_RELEASE and the WID/INIT_DATA parameters have no effect here.
module DP16KD (
    input  wire DIA17, DIA16, DIA15, DIA14, DIA13, DIA12, DIA11, DIA10, DIA9,
    input  wire DIA8, DIA7, DIA6, DIA5, DIA4, DIA3, DIA2, DIA1, DIA0,
    input  wire ADA13, ADA12, ADA11, ADA10, ADA9, ADA8, ADA7,
    input  wire ADA6, ADA5, ADA4, ADA3, ADA2, ADA1, ADA0,
    input  wire CEA, OCEA, CLKA, WEA, RSTA, CSA2, CSA1, CSA0,
    output wire DOA17, DOA16, DOA15, DOA14, DOA13, DOA12, DOA11, DOA10, DOA9,
    output wire DOA8, DOA7, DOA6, DOA5, DOA4, DOA3, DOA2, DOA1, DOA0,
    input  wire DIB17, DIB16, DIB15, DIB14, DIB13, DIB12, DIB11, DIB10, DIB9,
    input  wire DIB8, DIB7, DIB6, DIB5, DIB4, DIB3, DIB2, DIB1, DIB0,
    input  wire ADB13, ADB12, ADB11, ADB10, ADB9, ADB8, ADB7,
    input  wire ADB6, ADB5, ADB4, ADB3, ADB2, ADB1, ADB0,
    input  wire CEB, OCEB, CLKB, WEB, RSTB, CSB2, CSB1, CSB0,
    output wire DOB17, DOB16, DOB15, DOB14, DOB13, DOB12, DOB11, DOB10, DOB9,
    output wire DOB8, DOB7, DOB6, DOB5, DOB4, DOB3, DOB2, DOB1, DOB0
);
    parameter integer DATA_WIDTH_A = 18;
    parameter integer DATA_WIDTH_B = 18;
    parameter REGMODE_A = "NOREG";
    parameter REGMODE_B = "NOREG";
    parameter RESETMODE = "SYNC";
    parameter ASYNC_RESET_RELEASE = "SYNC";
    parameter CSDECODE_A = "0b000";
    parameter CSDECODE_B = "0b000";
    parameter WRITEMODE_A = "NORMAL";
    parameter WRITEMODE_B = "NORMAL";
    parameter CLKAMUX = "CLKA";
    parameter CLKBMUX = "CLKB";
    parameter GSR = "ENABLED";
    parameter integer WID = 0;
    parameter INIT_DATA = "STATIC";
    parameter [319:0] INITVAL_00 = 320'h0;
    parameter [319:0] INITVAL_01 = 320'h0;
    parameter [319:0] INITVAL_02 = 320'h0;
    parameter [319:0] INITVAL_03 = 320'h0;
    parameter [319:0] INITVAL_04 = 320'h0;
    parameter [319:0] INITVAL_05 = 320'h0;
    parameter [319:0] INITVAL_06 = 320'h0;
    parameter [319:0] INITVAL_07 = 320'h0;
    parameter [319:0] INITVAL_08 = 320'h0;
    parameter [319:0] INITVAL_09 = 320'h0;
    parameter [319:0] INITVAL_0A = 320'h0;
    parameter [319:0] INITVAL_0B = 320'h0;
    parameter [319:0] INITVAL_0C = 320'h0;
    parameter [319:0] INITVAL_0D = 320'h0;
    parameter [319:0] INITVAL_0E = 320'h0;
    parameter [319:0] INITVAL_0F = 320'h0;
    parameter [319:0] INITVAL_10 = 320'h0;
    parameter [319:0] INITVAL_11 = 320'h0;
    parameter [319:0] INITVAL_12 = 320'h0;
    parameter [319:0] INITVAL_13 = 320'h0;
    parameter [319:0] INITVAL_14 = 320'h0;
    parameter [319:0] INITVAL_15 = 320'h0;
    parameter [319:0] INITVAL_16 = 320'h0;
    parameter [319:0] INITVAL_17 = 320'h0;
    parameter [319:0] INITVAL_18 = 320'h0;
    parameter [319:0] INITVAL_19 = 320'h0;
    parameter [319:0] INITVAL_1A = 320'h0;
    parameter [319:0] INITVAL_1B = 320'h0;
    parameter [319:0] INITVAL_1C = 320'h0;
    parameter [319:0] INITVAL_1D = 320'h0;
    parameter [319:0] INITVAL_1E = 320'h0;
    parameter [319:0] INITVAL_1F = 320'h0;
    parameter [319:0] INITVAL_20 = 320'h0;
    parameter [319:0] INITVAL_21 = 320'h0;
    parameter [319:0] INITVAL_22 = 320'h0;
    parameter [319:0] INITVAL_23 = 320'h0;
    parameter [319:0] INITVAL_24 = 320'h0;
    parameter [319:0] INITVAL_25 = 320'h0;
    parameter [319:0] INITVAL_26 = 320'h0;
    parameter [319:0] INITVAL_27 = 320'h0;
    parameter [319:0] INITVAL_28 = 320'h0;
    parameter [319:0] INITVAL_29 = 320'h0;
    parameter [319:0] INITVAL_2A = 320'h0;
    parameter [319:0] INITVAL_2B = 320'h0;
    parameter [319:0] INITVAL_2C = 320'h0;
    parameter [319:0] INITVAL_2D = 320'h0;
    parameter [319:0] INITVAL_2E = 320'h0;
    parameter [319:0] INITVAL_2F = 320'h0;
    parameter [319:0] INITVAL_30 = 320'h0;
    parameter [319:0] INITVAL_31 = 320'h0;
    parameter [319:0] INITVAL_32 = 320'h0;
    parameter [319:0] INITVAL_33 = 320'h0;
    parameter [319:0] INITVAL_34 = 320'h0;
    parameter [319:0] INITVAL_35 = 320'h0;
    parameter [319:0] INITVAL_36 = 320'h0;
    parameter [319:0] INITVAL_37 = 320'h0;
    parameter [319:0] INITVAL_38 = 320'h0;
    parameter [319:0] INITVAL_39 = 320'h0;
    parameter [319:0] INITVAL_3A = 320'h0;
    parameter [319:0] INITVAL_3B = 320'h0;
    parameter [319:0] INITVAL_3C = 320'h0;
    parameter [319:0] INITVAL_3D = 320'h0;
    parameter [319:0] INITVAL_3E = 320'h0;
    parameter [319:0] INITVAL_3F = 320'h0;

    localparam [319:0] INIT_OR =
        INITVAL_00 | INITVAL_01 | INITVAL_02 | INITVAL_03 | INITVAL_04 | INITVAL_05
        | INITVAL_06 | INITVAL_07 | INITVAL_08 | INITVAL_09 | INITVAL_0A | INITVAL_0B
        | INITVAL_0C | INITVAL_0D | INITVAL_0E | INITVAL_0F | INITVAL_10 | INITVAL_11
        | INITVAL_12 | INITVAL_13 | INITVAL_14 | INITVAL_15 | INITVAL_16 | INITVAL_17
        | INITVAL_18 | INITVAL_19 | INITVAL_1A | INITVAL_1B | INITVAL_1C | INITVAL_1D
        | INITVAL_1E | INITVAL_1F | INITVAL_20 | INITVAL_21 | INITVAL_22 | INITVAL_23
        | INITVAL_24 | INITVAL_25 | INITVAL_26 | INITVAL_27 | INITVAL_28 | INITVAL_29
        | INITVAL_2A | INITVAL_2B | INITVAL_2C | INITVAL_2D | INITVAL_2E | INITVAL_2F
        | INITVAL_30 | INITVAL_31 | INITVAL_32 | INITVAL_33 | INITVAL_34 | INITVAL_35
        | INITVAL_36 | INITVAL_37 | INITVAL_38 | INITVAL_39 | INITVAL_3A | INITVAL_3B
        | INITVAL_3C | INITVAL_3D | INITVAL_3E | INITVAL_3F;

    // ------------------------------------------------------------------ configuration checks
    function integer width_ok(input integer w);
        width_ok = (w == 1 || w == 2 || w == 4 || w == 9 || w == 18 || w == 36) ? 1 : 0;
    endfunction

    // "0bXYZ" -> 3'bXYZ; cs_valid: the string has that form
    function [2:0] cs_code(input [39:0] s);
        cs_code = {s[23:16] == "1", s[15:8] == "1", s[7:0] == "1"};
    endfunction

    function integer cs_valid(input [39:0] s);
        integer i;
        begin
            cs_valid = (s[39:24] == "0b") ? 1 : 0;
            for (i = 0; i < 3; i = i + 1)
                if (s[8*i +: 8] != "0" && s[8*i +: 8] != "1") cs_valid = 0;
        end
    endfunction

    function integer mode_ok(input [8*15-1:0] m);
        mode_ok = (m == "NORMAL" || m == "WRITETHROUGH" || m == "READBEFOREWRITE") ? 1 : 0;
    endfunction

    localparam integer WA = DATA_WIDTH_A;
    localparam integer WB = DATA_WIDTH_B;
    localparam integer X36 = (WA == 36 && WB == 36) ? 1 : 0;     // pseudo-dual-port x36
    localparam integer WIDE_A = (WA == 9 || WA == 18) ? 1 : 0;
    localparam integer WIDE_B = (WB == 9 || WB == 18) ? 1 : 0;

    generate
        if (REGMODE_A != "NOREG" || REGMODE_B != "NOREG") begin : g_bad_regmode
            dp16kd_model_error_output_register_not_modelled u_err();
        end
        if (width_ok(WA) == 0 || width_ok(WB) == 0) begin : g_bad_width
            dp16kd_model_error_data_width_not_1_2_4_9_18_36 u_err();
        end
        if (WA != WB && !(WIDE_A == 1 && WIDE_B == 1)) begin : g_bad_mix
            dp16kd_model_error_mixed_widths_other_than_9_18 u_err();
        end
        if (INIT_OR != 320'h0 && !(WIDE_A == 1 && WIDE_B == 1) && X36 == 0) begin : g_bad_init
            dp16kd_model_error_initval_in_x1_x2_x4_mode u_err();
        end
        if (cs_valid(CSDECODE_A) == 0 || cs_valid(CSDECODE_B) == 0) begin : g_bad_cs
            dp16kd_model_error_csdecode_not_0bxxx u_err();
        end
        if (mode_ok(WRITEMODE_A) == 0 || mode_ok(WRITEMODE_B) == 0) begin : g_bad_wmode
            dp16kd_model_error_unknown_writemode u_err();
        end
        if (RESETMODE != "SYNC" && RESETMODE != "ASYNC") begin : g_bad_rmode
            dp16kd_model_error_unknown_resetmode u_err();
        end
        if ((CLKAMUX != "CLKA" && CLKAMUX != "INV") || (CLKBMUX != "CLKB" && CLKBMUX != "INV"))
        begin : g_bad_clkmux
            dp16kd_model_error_clkmux_not_clk_or_inv u_err();
        end
    endgenerate

    // ------------------------------------------------------------------ the array
    reg [17:0] mem [0:1023];

    task init_rows(input [5:0] blk, input [319:0] v);
        integer i;
        for (i = 0; i < 16; i = i + 1) mem[{blk, i[3:0]}] = v[20 * i +: 18];
    endtask

    integer r;
    initial begin
        for (r = 0; r < 1024; r = r + 1) mem[r] = 18'd0;
        init_rows(6'h00, INITVAL_00);
        init_rows(6'h01, INITVAL_01);
        init_rows(6'h02, INITVAL_02);
        init_rows(6'h03, INITVAL_03);
        init_rows(6'h04, INITVAL_04);
        init_rows(6'h05, INITVAL_05);
        init_rows(6'h06, INITVAL_06);
        init_rows(6'h07, INITVAL_07);
        init_rows(6'h08, INITVAL_08);
        init_rows(6'h09, INITVAL_09);
        init_rows(6'h0A, INITVAL_0A);
        init_rows(6'h0B, INITVAL_0B);
        init_rows(6'h0C, INITVAL_0C);
        init_rows(6'h0D, INITVAL_0D);
        init_rows(6'h0E, INITVAL_0E);
        init_rows(6'h0F, INITVAL_0F);
        init_rows(6'h10, INITVAL_10);
        init_rows(6'h11, INITVAL_11);
        init_rows(6'h12, INITVAL_12);
        init_rows(6'h13, INITVAL_13);
        init_rows(6'h14, INITVAL_14);
        init_rows(6'h15, INITVAL_15);
        init_rows(6'h16, INITVAL_16);
        init_rows(6'h17, INITVAL_17);
        init_rows(6'h18, INITVAL_18);
        init_rows(6'h19, INITVAL_19);
        init_rows(6'h1A, INITVAL_1A);
        init_rows(6'h1B, INITVAL_1B);
        init_rows(6'h1C, INITVAL_1C);
        init_rows(6'h1D, INITVAL_1D);
        init_rows(6'h1E, INITVAL_1E);
        init_rows(6'h1F, INITVAL_1F);
        init_rows(6'h20, INITVAL_20);
        init_rows(6'h21, INITVAL_21);
        init_rows(6'h22, INITVAL_22);
        init_rows(6'h23, INITVAL_23);
        init_rows(6'h24, INITVAL_24);
        init_rows(6'h25, INITVAL_25);
        init_rows(6'h26, INITVAL_26);
        init_rows(6'h27, INITVAL_27);
        init_rows(6'h28, INITVAL_28);
        init_rows(6'h29, INITVAL_29);
        init_rows(6'h2A, INITVAL_2A);
        init_rows(6'h2B, INITVAL_2B);
        init_rows(6'h2C, INITVAL_2C);
        init_rows(6'h2D, INITVAL_2D);
        init_rows(6'h2E, INITVAL_2E);
        init_rows(6'h2F, INITVAL_2F);
        init_rows(6'h30, INITVAL_30);
        init_rows(6'h31, INITVAL_31);
        init_rows(6'h32, INITVAL_32);
        init_rows(6'h33, INITVAL_33);
        init_rows(6'h34, INITVAL_34);
        init_rows(6'h35, INITVAL_35);
        init_rows(6'h36, INITVAL_36);
        init_rows(6'h37, INITVAL_37);
        init_rows(6'h38, INITVAL_38);
        init_rows(6'h39, INITVAL_39);
        init_rows(6'h3A, INITVAL_3A);
        init_rows(6'h3B, INITVAL_3B);
        init_rows(6'h3C, INITVAL_3C);
        init_rows(6'h3D, INITVAL_3D);
        init_rows(6'h3E, INITVAL_3E);
        init_rows(6'h3F, INITVAL_3F);
    end

    // bit offset of a W-bit word in its row: x9 lane AD[3]; x1/x2/x4 index AD[3:k] into the
    // 16 data bits (bit 8, the first lane's ninth bit, is skipped)
    function [4:0] offset(input integer w, input [3:0] ad);
        integer bitpos;
        begin
            if (w == 18) offset = 5'd0;
            else if (w == 9) offset = ad[3] ? 5'd9 : 5'd0;
            else begin
                bitpos = (ad >> (w == 4 ? 2 : w == 2 ? 1 : 0)) * w;
                offset = bitpos[4:0] + ((bitpos >= 8) ? 5'd1 : 5'd0);
            end
        end
    endfunction

    // the row bits a write changes: x18 per byte-enable ADx[1:0], else the word's field
    function [17:0] wr_mask(input integer w, input [3:0] ad);
        if (w == 18) wr_mask = {{9{ad[1]}}, {9{ad[0]}}};
        else wr_mask = ((18'd1 << w) - 18'd1) << offset(w, ad);
    endfunction

    localparam [17:0] WORD_A = (18'd1 << WA) - 18'd1;
    localparam [17:0] WORD_B = (18'd1 << WB) - 18'd1;
    localparam integer SYNC_RST = (RESETMODE == "SYNC") ? 1 : 0;

    // ------------------------------------------------------------------ port A
    wire [13:0] ad_a = {ADA13, ADA12, ADA11, ADA10, ADA9, ADA8, ADA7,
                        ADA6, ADA5, ADA4, ADA3, ADA2, ADA1, ADA0};
    wire [17:0] di_a = {DIA17, DIA16, DIA15, DIA14, DIA13, DIA12, DIA11, DIA10, DIA9,
                        DIA8, DIA7, DIA6, DIA5, DIA4, DIA3, DIA2, DIA1, DIA0};
    wire        clk_a = (CLKAMUX == "INV") ? ~CLKA : CLKA;
    wire        en_a  = CEA && ({CSA2, CSA1, CSA0} == cs_code(CSDECODE_A));
    wire [4:0]  off_a = offset(WA, ad_a[3:0]);
    wire [17:0] msk_a = wr_mask(WA, ad_a[3:0]);
    wire [17:0] row_a = mem[ad_a[13:4]];
    wire [17:0] new_a = (row_a & ~msk_a) | ((di_a << off_a) & msk_a);
    reg  [17:0] do_a_q;


    // ------------------------------------------------------------------ port B
    wire [13:0] ad_b = {ADB13, ADB12, ADB11, ADB10, ADB9, ADB8, ADB7,
                        ADB6, ADB5, ADB4, ADB3, ADB2, ADB1, ADB0};
    wire [17:0] di_b = {DIB17, DIB16, DIB15, DIB14, DIB13, DIB12, DIB11, DIB10, DIB9,
                        DIB8, DIB7, DIB6, DIB5, DIB4, DIB3, DIB2, DIB1, DIB0};
    wire        clk_b = (CLKBMUX == "INV") ? ~CLKB : CLKB;
    wire        en_b  = CEB && ({CSB2, CSB1, CSB0} == cs_code(CSDECODE_B));
    wire [4:0]  off_b = offset(WB, ad_b[3:0]);
    wire [17:0] msk_b = wr_mask(WB, ad_b[3:0]);
    wire [17:0] row_b = mem[ad_b[13:4]];
    wire [17:0] new_b = (row_b & ~msk_b) | ((di_b << off_b) & msk_b);
    reg  [17:0] do_b_q;


    // ------------------------------------------------------------------ writes and read data
    // what DOx shows after an enabled edge: the old word, or on a write as WRITEMODE says
    wire [17:0] rd_a = ((WEA && WRITEMODE_A == "WRITETHROUGH") ? new_a : row_a) >> off_a;
    wire        hold_a = WEA && WRITEMODE_A == "NORMAL";
    wire [17:0] rd_b = ((WEB && WRITEMODE_B == "WRITETHROUGH") ? new_b : row_b) >> off_b;
    wire        hold_b = WEB && WRITEMODE_B == "NORMAL";
    // x36: the two rows of word ADx[13:5], port A's write into them by byte enable ADA[3:0]
    wire [35:0] w36_old = {mem[{ad_a[13:5], 1'b1}], mem[{ad_a[13:5], 1'b0}]};
    wire [35:0] w36_msk = {{9{ad_a[3]}}, {9{ad_a[2]}}, {9{ad_a[1]}}, {9{ad_a[0]}}};
    wire [35:0] w36_new = (w36_old & ~w36_msk) | ({di_b, di_a} & w36_msk);
    wire [35:0] r36 = {mem[{ad_b[13:5], 1'b1}], mem[{ad_b[13:5], 1'b0}]};

    initial begin
        do_a_q = 18'd0;
        do_b_q = 18'd0;
    end

    generate
        if (X36 == 1) begin : g_x36
            always @(posedge clk_a) begin
                if (en_a && WEA) begin
                    mem[{ad_a[13:5], 1'b0}] <= w36_new[17:0];
                    mem[{ad_a[13:5], 1'b1}] <= w36_new[35:18];
                end
            end
            if (SYNC_RST == 1) begin : g_sync_rst
                always @(posedge clk_b) begin
                    if (RSTB) {do_b_q, do_a_q} <= 36'd0;
                    else if (en_b) {do_b_q, do_a_q} <= r36;
                end
            end else begin : g_async_rst
                always @(posedge clk_b or posedge RSTB) begin
                    if (RSTB) {do_b_q, do_a_q} <= 36'd0;
                    else if (en_b) {do_b_q, do_a_q} <= r36;
                end
            end
        end else begin : g_ports
            always @(posedge clk_a) begin
                if (en_a && WEA && !(SYNC_RST == 1 && RSTA)) mem[ad_a[13:4]] <= new_a;
            end
            always @(posedge clk_b) begin
                if (en_b && WEB && !(SYNC_RST == 1 && RSTB)) mem[ad_b[13:4]] <= new_b;
            end
            if (SYNC_RST == 1) begin : g_sync_rst
                always @(posedge clk_a) begin
                    if (RSTA) do_a_q <= 18'd0;
                    else if (en_a && !hold_a) do_a_q <= rd_a & WORD_A;
                end
                always @(posedge clk_b) begin
                    if (RSTB) do_b_q <= 18'd0;
                    else if (en_b && !hold_b) do_b_q <= rd_b & WORD_B;
                end
            end else begin : g_async_rst
                always @(posedge clk_a or posedge RSTA) begin
                    if (RSTA) do_a_q <= 18'd0;
                    else if (en_a && !hold_a) do_a_q <= rd_a & WORD_A;
                end
                always @(posedge clk_b or posedge RSTB) begin
                    if (RSTB) do_b_q <= 18'd0;
                    else if (en_b && !hold_b) do_b_q <= rd_b & WORD_B;
                end
            end
        end
    endgenerate

    assign {DOA17, DOA16, DOA15, DOA14, DOA13, DOA12, DOA11, DOA10, DOA9,
            DOA8, DOA7, DOA6, DOA5, DOA4, DOA3, DOA2, DOA1, DOA0} = do_a_q;
    assign {DOB17, DOB16, DOB15, DOB14, DOB13, DOB12, DOB11, DOB10, DOB9,
            DOB8, DOB7, DOB6, DOB5, DOB4, DOB3, DOB2, DOB1, DOB0} = do_b_q;
endmodule
`default_nettype wire
