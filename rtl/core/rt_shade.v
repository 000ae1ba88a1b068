`default_nettype none
// rt_shade: the frame unit's shading micro-sequencer (docs/frame.md "The shading program").
//
// Runs programs of a program ROM over the registers of path contexts: start (program id,
// context) -> the program's rows issue in order -> done (context). N_THR programs (slots, on
// different contexts) are in flight at once, their rows interleaved into the one issue stage
// (the other slot's row when both can move), so one program's rows fill the cycles another
// waits for its square root or divide. The ROM and its
// register numbering are GENERATED from the golden model's programs
// (rtunit.model.frame.PROGRAMS, by `python -m rtunit.model.shade --vh`, rtunit.model.shade
// for the encoding), so the instantiator includes build/gen/rt_shade_prog.vh and passes
// SHADE_PROG / SHADE_ENTRY / SHADE_WRITTEN / SHADE_NROWS / SHADE_NPROG / SHADE_NFLAG /
// SHADE_ROW_W (SHADE_WRITTEN: the registers some program writes, the only ones with a
// pending bit).
//
// A row is {op[3:0], dst[6:0], a[7:0], b[7:0], f[1:0]}. Operands: 0rrrrrrr a register,
// 10ssssss a source (read from the surroundings on the source port), 11cccccc a constant
// (0, 1, 1/2, 3, 1/pi rounded from float64 to the format, as the model's constants). Register
// numbers 0..63 are the context's own (the persistent names), 64..127 a scratch bank of the
// slot (a program's temporaries). FP operations go to the adder (add, sub), multiplier (mul),
// divider (div) and square root (sqrt) ports with {slot, destination register} as the tag;
// the sequencer's own logic does mov, neg, abs, lt (into a
// per-context flag, dst = flag number), sel (dst = flag f ? a : b), max, min (NaN-safe, the
// running value in a: (b > a) ? b : a, (b < a) ? b : a; fp_cmp) and ulp (2^(exponent(a) +
// ulp_shift_i - MAN_W), 0 for a zero exponent, clipped to [0, inf]). rtunit.model.frame.run
// is the reference, bit for bit.
//
// Pipeline: the ROM is read synchronously (per slot, the row under its program counter is a
// register); a row moves to the issue stage when its register operands and its destination
// have no result outstanding (a pending bit per slot and register number, set when the row
// moves, cleared when its result is written; a result written in that cycle is forwarded),
// reading its operands from the register file (two copies of a synchronous RAM, one per
// operand, (N_CTX+N_THR) x 64 words: block RAM) and its source; in the issue stage it goes
// to its FP unit, or computes and writes its result (logic). One result is written per
// cycle: adder, multiplier, divider, square root, logic, then a write of the register port,
// in that priority (the lower ones wait: their result ready is low). A slot's END row waits
// until nothing of its program is outstanding, then done_o pulses with done_ctx_o (one per
// cycle, the lower slot first).
//
// Drive:
// - start_valid_i / start_ready_o (ready while a slot is free) with start_prog_i (the
//   SH_PROG_* number) and start_ctx_i, a context that runs no program; done_o pulses with
//   done_ctx_o in the cycle a program ends.
// - Source port: src_en_o with src_addr_o (SH_SRC_* number) and src_ctx_o (the context of
//   the row that reads it) asks for a value; src_data_i must carry it in the next cycle (a synchronous
//   read of the FRAME registers / the context's light record).
// - Register port: x_valid_i / x_ready_o with x_we_i, x_ctx_i, x_reg_i (a persistent
//   register, SH_REG_*), x_wdata_i. A write is taken when no result is written that cycle; a
//   read when the sequencer reads no operand that cycle, and returns x_rdata_o with the
//   context's flags x_rflags_o in the next cycle, with x_rvalid_o (no backpressure). Writes
//   to the running context's registers while its program runs are not ordered with it.
// - FP port: fq_o / fr_i, the client port of an rt_fpu with UNITS = 4 (rt_fpu_port.vh; any
//   latency, any stalls, results in order per unit): tag = {slot, destination register}.
// ulp_shift_i must be stable while a program runs.
module rt_shade #(
    parameter integer EXP_W  = 8,    // float exponent bits
    parameter integer MAN_W  = 23,   // float fraction bits
    parameter integer N_CTX  = 4,    // path contexts (1..255)
    parameter integer ROW_W  = 29,   // SHADE_ROW_W of the generated header (checked)
    parameter integer NROWS  = 1,    // SHADE_NROWS: ROM rows (1..512)
    parameter integer NPROG  = 1,    // SHADE_NPROG: programs (1..16)
    parameter integer NFLAG  = 1,    // SHADE_NFLAG: flags per context (1..4)
    parameter [ROW_W*NROWS-1:0] PROG  = {ROW_W*NROWS{1'b1}},  // SHADE_PROG, row 0 low
    parameter [9*NPROG-1:0]     ENTRY = {9*NPROG{1'b0}},      // SHADE_ENTRY, program 0 low
    parameter [127:0]           WRITTEN = {128{1'b1}},        // SHADE_WRITTEN: pending bits
    parameter integer N_THR  = 2,    // programs in flight (1, 2), on different contexts
    parameter integer CTX_W  = (N_CTX > 1) ? $clog2(N_CTX) : 1   // context id bits
) (
    input  wire                   clk,
    input  wire                   rst,
    // program control
    input  wire                   start_valid_i,
    output wire                   start_ready_o,
    input  wire [3:0]             start_prog_i,
    input  wire [CTX_W-1:0]       start_ctx_i,
    output wire                   done_o,
    output wire [CTX_W-1:0]       done_ctx_o,
    input  wire [7:0]             ulp_shift_i,
    // source read port
    output wire                   src_en_o,
    output wire [5:0]             src_addr_o,
    output wire [CTX_W-1:0]       src_ctx_o,
    input  wire [EXP_W+MAN_W:0]   src_data_i,
    // register port
    input  wire                   x_valid_i,
    output wire                   x_ready_o,
    input  wire                   x_we_i,
    input  wire [CTX_W-1:0]       x_ctx_i,
    input  wire [5:0]             x_reg_i,
    input  wire [EXP_W+MAN_W:0]   x_wdata_i,
    output wire                   x_rvalid_o,
    output wire [EXP_W+MAN_W:0]   x_rdata_o,
    output wire [NFLAG-1:0]       x_rflags_o,
    // adder, multiplier, divider, square root: an rt_fpu client port (rt_fpu_port.vh,
    // UNITS = 4; tag = {slot, destination register}, 8 bits)
    output wire [4*(2*(EXP_W+MAN_W+1)+3+8)-1:0] fq_o,
    input  wire [4*(EXP_W+MAN_W+1+2+8)-1:0]     fr_i
);
    localparam integer W     = 1 + EXP_W + MAN_W;
    `include "rt_fpu_port.vh"
    localparam integer BIAS  = (1 << (EXP_W - 1)) - 1;
    localparam integer BANKS = N_CTX + N_THR;             // contexts + a scratch bank per slot
    localparam integer BK_W  = $clog2(BANKS);
    localparam integer AW    = BK_W + 6;                  // register file address
    localparam [EXP_W-1:0] EMAX = {EXP_W{1'b1}};

    // operation codes (rtunit.model.shade.OPCODES)
    localparam [3:0] OP_ADD = 4'd0, OP_SUB = 4'd1, OP_MUL = 4'd2, OP_DIV = 4'd3,
                     OP_SQRT = 4'd4, OP_MOV = 4'd5, OP_NEG = 4'd6, OP_ABS = 4'd7,
                     OP_LT = 4'd8, OP_SEL = 4'd9, OP_MAX = 4'd10, OP_MIN = 4'd11,
                     OP_ULP = 4'd12, OP_END = 4'd15;
    // where an issuing operand's value comes from
    localparam [1:0] FROM_HOLD = 2'd0, FROM_RAM = 2'd1, FROM_SRC = 2'd2;

    generate
        if (ROW_W != 29 || NROWS < 1 || NROWS > 512 || NPROG < 1 || NPROG > 16
            || NFLAG < 1 || NFLAG > 4) begin : g_bad_prog
            rtunit_param_error_rt_shade_program u_err();
        end
        if (N_CTX < 1 || N_CTX > 255 || (1 << CTX_W) < N_CTX || N_THR < 1 || N_THR > 2
            || N_THR > N_CTX) begin : g_bad_ctx
            rtunit_param_error_rt_shade_n_ctx u_err();
        end
        if (EXP_W < 3 || EXP_W > 11 || MAN_W < 2 || MAN_W > 52) begin : g_bad_fmt
            rtunit_param_error_rt_shade_format u_err();
        end
    endgenerate

    // ---------------------------------------------------------------- constants
    // 1/pi: float64's value (the model's np.pi), rounded to nearest even to MAN_W+1 bits
    localparam integer     E_INVPI_I = BIAS - 2;
    localparam [EXP_W-1:0] E_INVPI = E_INVPI_I[EXP_W-1:0];
    function [W-1:0] inv_pi;
        input integer m;                              // MAN_W
        reg [52:0] sig;
        reg [52:0] kept;
        reg        rb, st;
        integer    sh;
        begin
            sig  = 53'h145F306DC9C883;                // 1/pi = sig * 2^-54
            sh   = 52 - m;
            kept = sig >> sh;
            rb   = (sh > 0) ? sig[sh-1] : 1'b0;
            st   = (sh > 1) ? |(sig & ((53'd1 << (sh - 1)) - 53'd1)) : 1'b0;
            kept = kept + {52'd0, rb & (st | kept[0])};
            inv_pi = {1'b0, E_INVPI, kept[MAN_W-1:0]};
        end
    endfunction
    localparam [W-1:0] K_ONE   = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    localparam [W-1:0] K_HALF  = {1'b0, 1'b0, {(EXP_W-2){1'b1}}, 1'b0, {MAN_W{1'b0}}};
    localparam [W-1:0] K_THREE = {1'b0, 1'b1, {(EXP_W-1){1'b0}}, 1'b1, {(MAN_W-1){1'b0}}};
    localparam [W-1:0] K_INVPI = inv_pi(MAN_W);
    function [W-1:0] konst(input [5:0] k);
        case (k)
            6'd1:    konst = K_ONE;
            6'd2:    konst = K_HALF;
            6'd3:    konst = K_THREE;
            6'd4:    konst = K_INVPI;
            default: konst = {W{1'b0}};
        endcase
    endfunction

    // ---------------------------------------------------------------- program slots
    reg [N_THR-1:0] run_q;           // slot t runs a program
    reg [CTX_W-1:0] ctx_q [0:N_THR-1];
    wire [ROW_W*N_THR-1:0] rows;     // per slot: the ROM row under its program counter (g_rom)
    reg [127:0]     pend_q [0:N_THR-1];  // a result is outstanding, per register
    reg             rr_q;            // the slot whose row moved last
    reg             wb_en;           // the write port: a result is written this cycle
    reg             wb_thr;          // ...of slot wb_thr's program
    reg [6:0]       wb_reg;
    reg [W-1:0]     wb_data;
    reg             i_v_q;           // the issue stage holds a row
    reg             i_thr_q;         // ...of slot i_thr_q's program

    // the FP units' responses (rt_fpu_port.vh: unit u at position u of every field)
    wire [3:0]     f_rdy, f_rv;
    wire [4*W-1:0] f_y;
    wire [31:0]    f_tag;
    assign {f_tag, f_y, f_rv, f_rdy} = fr_i;

    // per slot: the row under its program counter can move to issue / the program is done
    reg [N_THR-1:0] t_ready, t_done, t_fwa, t_fwb;
    reg [3:0]       t_op;
    reg [6:0]       t_dst;
    reg [7:0]       t_a, t_b;
    reg             t_wr;
    integer t, tp;                           // loop variables, one per always block
    always @* begin
        for (t = 0; t < N_THR; t = t + 1) begin
            t_op  = rows[ROW_W*t+25 +: 4];
            t_dst = rows[ROW_W*t+18 +: 7];
            t_a   = rows[ROW_W*t+10 +: 8];
            t_b   = rows[ROW_W*t+2 +: 8];
            t_wr  = (t_op != OP_LT) && (t_op != OP_END);
            // a pending operand being written this cycle is forwarded from the write port
            t_fwa[t] = !t_a[7] && wb_en && (wb_thr == t[0]) && (wb_reg == t_a[6:0]);
            t_fwb[t] = !t_b[7] && wb_en && (wb_thr == t[0]) && (wb_reg == t_b[6:0]);
            // a divide / square root moves only while its unit is free, so that it does not
            // hold the issue stage (and the other slot) while the unit works
            t_ready[t] = run_q[t] && (t_op != OP_END)
                       && !(t_op == OP_DIV && !f_rdy[FP_DIV])
                       && !(t_op == OP_SQRT && !f_rdy[FP_SQRT])
                       && !(!t_a[7] && pend_q[t][t_a[6:0]] && !t_fwa[t])
                       && !(!t_b[7] && pend_q[t][t_b[6:0]] && !t_fwb[t])
                       && !(t_wr && pend_q[t][t_dst]
                            && !(wb_en && (wb_thr == t[0]) && (wb_reg == t_dst)));
            t_done[t] = run_q[t] && (t_op == OP_END) && !(i_v_q && (i_thr_q == t[0]))
                      && (pend_q[t] == 128'd0);
        end
    end
    // the slot that moves: the other one than last time when both can
    wire            m_thr = (N_THR == 2 && t_ready[N_THR-1] && (!t_ready[0] || !rr_q));
    wire [ROW_W-1:0] m_row = rows[ROW_W*m_thr +: ROW_W];
    wire [CTX_W-1:0] m_ctx = ctx_q[m_thr];
    wire [3:0] r_op  = m_row[28:25];
    wire [6:0] r_dst = m_row[24:18];
    wire [7:0] r_a   = m_row[17:10];
    wire [7:0] r_b   = m_row[9:2];
    wire [1:0] r_f   = m_row[1:0];
    wire r_a_reg = !r_a[7];
    wire r_b_reg = !r_b[7];
    wire r_a_src = r_a[7:6] == 2'b10;
    wire r_b_src = r_b[7:6] == 2'b10;
    wire r_wr    = (r_op != OP_LT) && (r_op != OP_END);
    wire fw_a    = t_fwa[m_thr];
    wire fw_b    = t_fwb[m_thr];
    // one done per cycle (the lower slot first), a start into the lowest free slot
    wire            d_thr = (N_THR == 2) && !t_done[0];
    wire            done  = |t_done;
    wire            s_thr = (N_THR == 2) && run_q[0];

    // ---------------------------------------------------------------- issue stage
    reg [CTX_W-1:0] i_ctx_q;
    reg [3:0]   i_op_q;
    reg [6:0]   i_dst_q;
    reg [1:0]   i_f_q;
    reg [1:0]   i_afrom_q, i_bfrom_q;
    reg [W-1:0] hold_a_q, hold_b_q;
    reg [W-1:0] ram_a_q, ram_b_q;
    wire [W-1:0] opa = (i_afrom_q == FROM_RAM) ? ram_a_q :
                       (i_afrom_q == FROM_SRC) ? src_data_i : hold_a_q;
    wire [W-1:0] opb = (i_bfrom_q == FROM_RAM) ? ram_b_q :
                       (i_bfrom_q == FROM_SRC) ? src_data_i : hold_b_q;

    wire i_add   = i_v_q && (i_op_q == OP_ADD || i_op_q == OP_SUB);
    wire i_mul   = i_v_q && (i_op_q == OP_MUL);
    wire i_div   = i_v_q && (i_op_q == OP_DIV);
    wire i_sqrt  = i_v_q && (i_op_q == OP_SQRT);
    wire i_lt    = i_v_q && (i_op_q == OP_LT);
    wire i_logic = i_v_q && (i_op_q >= OP_MOV) && (i_op_q != OP_LT) && (i_op_q != OP_END);
    wire [7:0] i_tag = {i_thr_q, i_dst_q};

    // write port: adder, multiplier, divider, square root, logic, register port
    wire g_mul   = !f_rv[FP_ADD];
    wire g_div   = g_mul && !f_rv[FP_MUL];
    wire g_sqrt  = g_div && !f_rv[FP_DIV];
    wire g_logic = g_sqrt && !f_rv[FP_SQRT];
    wire g_x     = g_logic && !i_logic;

    wire i_fire = (i_add && f_rdy[FP_ADD]) || (i_mul && f_rdy[FP_MUL])
                || (i_div && f_rdy[FP_DIV]) || (i_sqrt && f_rdy[FP_SQRT])
                || i_lt || (i_logic && g_logic);

    wire r_go    = (|t_ready) && (!i_v_q || i_fire);
    wire start   = start_valid_i && !(&run_q);

    // ---------------------------------------------------------------- logic operations
    wire        cmp_lt;
    wire        cmp_eq_unused, cmp_un_unused;
    wire        swap = (i_op_q == OP_MIN);
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp (
        .a_i(swap ? opb : opa), .b_i(swap ? opa : opb),
        .lt_o(cmp_lt), .eq_o(cmp_eq_unused), .unord_o(cmp_un_unused)
    );
    reg  [N_CTX*NFLAG-1:0] flags_q;              // NFLAG bits per context
    wire [NFLAG-1:0] cur_flags = flags_q[i_ctx_q*NFLAG +: NFLAG];
    wire [3:0]       flags4    = {{(4-NFLAG){1'b0}}, cur_flags};
    wire             sel_flag  = flags4[i_f_q];
    // ulp: 2^(e + ulp_shift - MAN_W) as a float, clipped to [0, EMAX] (EMAX: inf)
    wire [EXP_W-1:0] ue  = opa[W-2:MAN_W];
    localparam integer       U_MAN_I = MAN_W;
    localparam signed [13:0] U_MAN  = U_MAN_I[13:0];
    localparam signed [13:0] U_EMAX = (1 << EXP_W) - 1;
    wire signed [13:0] ut = $signed({{(14-EXP_W){1'b0}}, ue}) + $signed({6'd0, ulp_shift_i})
                          - U_MAN;
    wire [EXP_W-1:0] uf = (ut <= 14'sd0) ? {EXP_W{1'b0}} :
                          (ut >= U_EMAX) ? EMAX : ut[EXP_W-1:0];
    wire [W-1:0] ulp = (ue == {EXP_W{1'b0}}) ? {W{1'b0}} : {1'b0, uf, {MAN_W{1'b0}}};
    reg  [W-1:0] lres;
    always @* begin
        case (i_op_q)
            OP_NEG:  lres = {~opa[W-1], opa[W-2:0]};
            OP_ABS:  lres = {1'b0, opa[W-2:0]};
            OP_SEL:  lres = sel_flag ? opa : opb;
            OP_MAX:  lres = cmp_lt ? opb : opa;
            OP_MIN:  lres = cmp_lt ? opb : opa;
            OP_ULP:  lres = ulp;
            default: lres = opa;                    // OP_MOV
        endcase
    end

    // ---------------------------------------------------------------- write back
    always @* begin
        wb_en = 1'b1;
        if (f_rv[FP_ADD]) begin
            {wb_thr, wb_reg} = f_tag[FP_ADD*8 +: 8];  wb_data = f_y[FP_ADD*W +: W];
        end else if (f_rv[FP_MUL]) begin
            {wb_thr, wb_reg} = f_tag[FP_MUL*8 +: 8];  wb_data = f_y[FP_MUL*W +: W];
        end else if (f_rv[FP_DIV]) begin
            {wb_thr, wb_reg} = f_tag[FP_DIV*8 +: 8];  wb_data = f_y[FP_DIV*W +: W];
        end else if (f_rv[FP_SQRT]) begin
            {wb_thr, wb_reg} = f_tag[FP_SQRT*8 +: 8]; wb_data = f_y[FP_SQRT*W +: W];
        end else if (i_logic) begin
            {wb_thr, wb_reg} = i_tag;          wb_data = lres;
        end else begin
            wb_en = 1'b0; {wb_thr, wb_reg} = {2'b00, x_reg_i}; wb_data = x_wdata_i;
        end
    end
    wire          x_wr   = x_valid_i && x_we_i && g_x;
    wire          x_rd   = x_valid_i && !x_we_i && !r_go;
    wire [BK_W-1:0] x_bank = {{(BK_W-CTX_W){1'b0}}, x_ctx_i};
    // register r of the program in slot th: its context's, or the slot's scratch bank
    function [AW-1:0] raddr(input [6:0] r, input th, input [CTX_W-1:0] ctx);
        raddr = {r[6] ? N_CTX[BK_W-1:0] + {{(BK_W-1){1'b0}}, th}
                      : {{(BK_W-CTX_W){1'b0}}, ctx}, r[5:0]};
    endfunction
    wire          ram_we = wb_en || x_wr;
    wire [AW-1:0] ram_wa = wb_en ? raddr(wb_reg, wb_thr, ctx_q[wb_thr]) : {x_bank, x_reg_i};

    // the register file: two copies (one per operand), one write port
    reg [W-1:0] rf_a [0:(1 << AW)-1];
    reg [W-1:0] rf_b [0:(1 << AW)-1];
    wire          rd_a_en = r_go || x_rd;
    wire [AW-1:0] rd_a    = r_go ? raddr(r_a[6:0], m_thr, m_ctx) : {x_bank, x_reg_i};
    wire [AW-1:0] rd_b    = raddr(r_b[6:0], m_thr, m_ctx);
    always @(posedge clk) begin
        if (ram_we) rf_a[ram_wa] <= wb_data;
        if (rd_a_en) ram_a_q <= rf_a[rd_a];
    end
    always @(posedge clk) begin
        if (ram_we) rf_b[ram_wa] <= wb_data;
        if (r_go) ram_b_q <= rf_b[rd_b];
    end

    // ---------------------------------------------------------------- outputs
    assign start_ready_o = !(&run_q);
    assign done_o        = done;
    assign done_ctx_o    = ctx_q[d_thr];
    assign src_en_o      = r_go && (r_a_src || r_b_src);
    assign src_addr_o    = r_a_src ? r_a[5:0] : r_b[5:0];
    assign src_ctx_o     = m_ctx;
    assign x_ready_o     = x_we_i ? g_x : !r_go;

    reg              x_rv_q;
    reg [NFLAG-1:0]  x_rf_q;
    assign x_rvalid_o = x_rv_q;
    assign x_rdata_o  = ram_a_q;
    assign x_rflags_o = x_rf_q;

    // every unit gets the issue stage's operands and tag; the adder's result is always taken
    assign fq_o = {{4{i_tag}}, g_sqrt, g_div, g_mul, 1'b1, 3'b000, i_op_q == OP_SUB,
                   {4{opb}}, {4{opa}}, i_sqrt, i_div, i_mul, i_add};

    // ---------------------------------------------------------------- sequencing
    // the program ROM, one copy per slot (a block RAM read every cycle at the slot's next row)
    wire [8:0] entry = ENTRY[9*start_prog_i +: 9];
    genvar gs;
    generate
        for (gs = 0; gs < N_THR; gs = gs + 1) begin : g_rom
            reg [ROW_W-1:0] rom [0:511];       // rows past the program: END
            integer ri;
            initial begin
                for (ri = 0; ri < 512; ri = ri + 1) begin
                    rom[ri] = {ROW_W{1'b1}};
                    if (ri < NROWS) rom[ri] = PROG[ROW_W*ri +: ROW_W];
                end
            end
            reg [ROW_W-1:0] row_q;
            reg [8:0]       pc_q;
            wire [8:0] adr = (start && (s_thr == gs)) ? entry :
                             (r_go && (m_thr == gs)) ? pc_q + 9'd1 : pc_q;
            always @(posedge clk) begin
                row_q <= rom[adr];
                pc_q  <= adr;
            end
            assign rows[ROW_W*gs +: ROW_W] = row_q;
        end
    endgenerate

    // pending bits: set when a writing row moves to issue, cleared when its result is written
    wire [127:0] pend_set = (r_go && r_wr) ? (128'd1 << r_dst) : 128'd0;
    wire [127:0] pend_clr = wb_en ? (128'd1 << wb_reg) : 128'd0;

    always @(posedge clk) begin
        if (rst) begin
            run_q  <= {N_THR{1'b0}};
            i_v_q  <= 1'b0;
            x_rv_q <= 1'b0;
            rr_q   <= 1'b0;
            for (tp = 0; tp < N_THR; tp = tp + 1) pend_q[tp] <= 128'd0;
        end else begin
            if (start) begin
                run_q[s_thr] <= 1'b1;
                ctx_q[s_thr] <= start_ctx_i;
            end
            if (done) run_q[d_thr] <= 1'b0;
            if (r_go)        i_v_q <= 1'b1;
            else if (i_fire) i_v_q <= 1'b0;
            if (r_go) rr_q <= m_thr;
            for (tp = 0; tp < N_THR; tp = tp + 1)
                pend_q[tp] <= ((pend_q[tp] & ~((wb_thr == tp[0]) ? pend_clr : 128'd0))
                              | ((m_thr == tp[0]) ? pend_set : 128'd0)) & WRITTEN;
            x_rv_q <= x_rd;
        end
        if (x_rd) x_rf_q <= flags_q[x_ctx_i*NFLAG +: NFLAG];
        if (i_lt) flags_q[i_ctx_q*NFLAG + {30'd0, i_dst_q[1:0]}] <= cmp_lt;
        // issue stage: take the row, or keep the operands while it waits for its unit
        if (r_go) begin
            i_thr_q   <= m_thr;
            i_ctx_q   <= m_ctx;
            i_op_q    <= r_op;
            i_dst_q   <= r_dst;
            i_f_q     <= r_f;
            i_afrom_q <= fw_a ? FROM_HOLD : r_a_reg ? FROM_RAM : r_a_src ? FROM_SRC : FROM_HOLD;
            i_bfrom_q <= fw_b ? FROM_HOLD : r_b_reg ? FROM_RAM : r_b_src ? FROM_SRC : FROM_HOLD;
            hold_a_q  <= fw_a ? wb_data : konst(r_a[5:0]);
            hold_b_q  <= fw_b ? wb_data : konst(r_b[5:0]);
        end else if (i_v_q && !i_fire) begin
            i_afrom_q <= FROM_HOLD;
            i_bfrom_q <= FROM_HOLD;
            hold_a_q  <= opa;
            hold_b_q  <= opb;
        end
    end
endmodule
`default_nettype wire
