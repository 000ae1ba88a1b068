`default_nettype none
`include "sdram_timing.vh"
// sdram_model: cycle-level model of a x16 SDR SDRAM (simulation only) that checks timing.
//
// Models what a controller can observe: banks with one open row each, burst length 1/2/4/8
// sequential bursts as programmed by the mode register, CAS latency 2/3 read data on dq_o
// (dq_oe_o high while the model drives the bus), writes with per-byte DQM masks, auto refresh.
// Commands are sampled on the rising clock edge, as by the chip; the clock is the
// controller's (in phase).
//
// Checks, each against the datasheet value in ns (elapsed clocks * 1e9 >= t_ns * CLOCK_HZ):
// tRCD (ACT -> READ/WRITE), tRP (PRE -> ACT/REF/MRS), tRAS (ACT -> PRE; a row open no
// longer than tRAS max), tRC (ACT -> ACT, same bank), tRRD (ACT -> ACT, other bank), tWR
// (last write beat -> PRE), tRFC (REF -> any command but NOP), tMRD (MRS -> any), the
// refresh interval (no more than tREFI between two REFs once initialised), the power-up
// wait, and protocol errors: ACT on an open bank, READ/WRITE on a closed bank, REF/MRS with
// a bank open, a command before initialisation (precharge all, INIT_REFS refreshes, mode
// register set), a read or write interrupting a burst, a PRE cutting a burst short, the bus
// driven by both sides, write data not driven, an access outside the modelled storage.
// Every violation is printed ("sdram_model: VIOLATION <name> ...") and counted in errors_o;
// refreshes_o counts REF commands.
//
// The checked timings can be changed at run time (plusargs sdram_trcd_ns=, sdram_trp_ns=,
// sdram_tras_ns=, sdram_trasmax_ns=, sdram_trc_ns=, sdram_twr_ns=, sdram_trfc_ns=,
// sdram_trefi_ns=) so a test can demand more than a controller gives and see the checker
// fire.
//
// Storage: 2**MEM_AW halfwords, indexed {row, bank, column} (low bits of the row); an access
// to a row beyond it is a violation (storage), not an alias.
module sdram_model #(
    parameter integer CLOCK_HZ   = 50_000_000,
    parameter integer ROW_W      = 13,
    parameter integer COL_W      = 9,
    parameter integer BANK_W     = 2,
    parameter integer MEM_AW     = 16,          // log2 of the halfwords stored
    parameter integer T_RCD_NS   = `SDRAM_T_RCD_NS,
    parameter integer T_RP_NS    = `SDRAM_T_RP_NS,
    parameter integer T_RAS_NS   = `SDRAM_T_RAS_NS,
    parameter integer T_RC_NS    = `SDRAM_T_RC_NS,
    parameter integer T_RRD_NS   = `SDRAM_T_RRD_NS,
    parameter integer T_WR_NS    = `SDRAM_T_WR_NS,
    parameter integer T_RFC_NS   = `SDRAM_T_RFC_NS,
    parameter integer T_MRD_NS   = `SDRAM_T_MRD_NS,
    parameter integer T_REFI_NS  = `SDRAM_T_REFI_NS,
    parameter integer T_INIT_NS  = `SDRAM_T_INIT_NS,
    parameter integer T_RAS_MAX_NS = `SDRAM_T_RAS_MAX_NS,
    parameter integer INIT_REFS  = 2,
    parameter integer VERBOSE    = 1            // print each violation (the first 20)
) (
    input  wire              clk,
    input  wire              cke,
    input  wire              csn,
    input  wire              rasn,
    input  wire              casn,
    input  wire              wen,
    input  wire [BANK_W-1:0] ba,
    input  wire [ROW_W-1:0]  a,
    input  wire [1:0]        dqm,
    input  wire [15:0]       dq_i,              // the controller's DQ outputs
    input  wire              dq_oe_i,           // the controller drives DQ
    output reg  [15:0]       dq_o,
    output reg               dq_oe_o,
    output reg  [31:0]       errors_o,
    output reg  [31:0]       refreshes_o,
    output reg               init_done_o
);
    localparam integer NB = 1 << BANK_W;
    localparam integer MAXBL = 8;
    localparam integer RBITS = MEM_AW - BANK_W - COL_W;    // row bits stored

    generate
        if (RBITS < 1 || RBITS > ROW_W || MEM_AW > 28) begin : g_bad_mem
            rtunit_param_error_sdram_model_mem_aw u_err ();
        end
    endgenerate

    reg [15:0] mem [0:(1 << MEM_AW) - 1];

    // checked timings (ns), plusargs may override
    integer t_rcd, t_rp, t_ras, t_rc, t_rrd, t_wr, t_rfc, t_mrd, t_refi, t_ras_max;
    initial begin
        t_rcd = T_RCD_NS; t_rp = T_RP_NS; t_ras = T_RAS_NS; t_rc = T_RC_NS; t_rrd = T_RRD_NS;
        t_wr = T_WR_NS; t_rfc = T_RFC_NS; t_mrd = T_MRD_NS; t_refi = T_REFI_NS;
        t_ras_max = T_RAS_MAX_NS;
        if ($value$plusargs("sdram_trcd_ns=%d", t_rcd)) ;
        if ($value$plusargs("sdram_trp_ns=%d", t_rp)) ;
        if ($value$plusargs("sdram_tras_ns=%d", t_ras)) ;
        if ($value$plusargs("sdram_trasmax_ns=%d", t_ras_max)) ;
        if ($value$plusargs("sdram_trc_ns=%d", t_rc)) ;
        if ($value$plusargs("sdram_twr_ns=%d", t_wr)) ;
        if ($value$plusargs("sdram_trfc_ns=%d", t_rfc)) ;
        if ($value$plusargs("sdram_trefi_ns=%d", t_refi)) ;
    end

    // ------------------------------------------------------------------ time
    reg [63:0] now;                             // clock edges since start
    localparam [63:0] NEVER = 64'h0000_8000_0000_0000;
    reg [63:0] last_act [0:NB-1];
    reg [63:0] last_pre [0:NB-1];
    reg [63:0] last_wr  [0:NB-1];               // edge of the last write beat
    reg [63:0] last_rw;                         // edge of the last READ/WRITE command
    reg [63:0] last_act_any, last_ref, last_mrs;
    reg [NB-1:0]     open;
    reg [ROW_W-1:0]  row [0:NB-1];
    reg [BANK_W-1:0] last_act_bank, rw_bank;
    reg              rw_is_read;
    integer cas, bl;
    reg     pre_all_seen, mrs_seen;
    integer init_refs;

    // a - b clocks at CLOCK_HZ lasts at least ns nanoseconds
    function ok;
        input [63:0] at, since;
        input integer ns;
        reg [63:0] nsw;
        begin
            nsw = {32'd0, ns};
            ok = (since == NEVER) || ((at - since) * 64'd1_000_000_000 >= nsw * CLOCK_HZ);
        end
    endfunction

    task violation;
        input [8*12-1:0] name;
        input [BANK_W-1:0] bank;
        begin
            errors_o = errors_o + 1;
            if (VERBOSE != 0 && errors_o < 20)
                $display("sdram_model: VIOLATION %0s bank %0d at clock %0d", name, bank, now);
        end
    endtask

    // read return pipeline: dl_v/dl_d[k] go on the bus k edges from now
    reg        dl_v [1:MAXBL+3];
    reg [15:0] dl_d [1:MAXBL+3];
    // write burst in progress
    integer    wr_left, wr_beat;
    reg [COL_W-1:0]  wr_start;
    reg              refi_flag;                 // tREFI already reported for this interval

    wire [2:0] cmd = {rasn, casn, wen};
    localparam [2:0] NOP = 3'b111, ACT = 3'b011, RD = 3'b101, WR = 3'b100, PRE = 3'b010,
                     REF = 3'b001, MRS = 3'b000;

    function [MEM_AW-1:0] maddr;
        input [ROW_W-1:0] r;
        input [BANK_W-1:0] bk;
        input [COL_W-1:0] c;
        begin
            maddr = {r[RBITS-1:0], bk, c};
        end
    endfunction

    integer i, j;
    reg [COL_W-1:0] col;
    initial begin
        now = 0;
        errors_o = 0;
        refreshes_o = 0;
        init_done_o = 0;
        dq_o = 16'h0;
        dq_oe_o = 0;
        open = {NB{1'b0}};
        last_rw = NEVER; last_act_any = NEVER; last_ref = NEVER; last_mrs = NEVER;
        rw_bank = 0; rw_is_read = 0; last_act_bank = 0;
        cas = 2; bl = 2;
        pre_all_seen = 0; mrs_seen = 0; init_refs = 0;
        wr_left = 0; wr_beat = 0; wr_start = 0; refi_flag = 0;
        for (i = 0; i < NB; i = i + 1) begin
            last_act[i] = NEVER; last_pre[i] = NEVER; last_wr[i] = NEVER; row[i] = 0;
        end
        for (i = 1; i <= MAXBL + 3; i = i + 1) begin
            dl_v[i] = 0; dl_d[i] = 0;
        end
        for (i = 0; i < (1 << MEM_AW); i = i + 1)
            mem[i] = 16'h0;
    end

    always @(posedge clk) begin
        now <= now + 1;
        // read data pipeline
        dq_o    <= dl_d[1];
        dq_oe_o <= dl_v[1];
        for (i = 1; i < MAXBL + 3; i = i + 1) begin
            dl_v[i] <= dl_v[i + 1];
            dl_d[i] <= dl_d[i + 1];
        end
        dl_v[MAXBL + 3] <= 1'b0;
        if (dq_oe_o && dq_oe_i)
            violation("bus_conflict", 0);
        // write burst beats after the first
        if (wr_left > 0) begin
            if (!dq_oe_i)
                violation("wr_undriven", rw_bank);
            if (!dqm[0]) mem[maddr(row[rw_bank], rw_bank, bcol(wr_start, wr_beat))][7:0]
                <= dq_i[7:0];
            if (!dqm[1]) mem[maddr(row[rw_bank], rw_bank, bcol(wr_start, wr_beat))][15:8]
                <= dq_i[15:8];
            last_wr[rw_bank] <= now;
            wr_left <= wr_left - 1;
            wr_beat <= wr_beat + 1;
        end
        // a row open for longer than tRAS(max)
        for (i = 0; i < NB; i = i + 1)
            if (open[i] && (now - last_act[i]) * 64'd1_000_000_000 >
                           {32'd0, t_ras_max} * CLOCK_HZ &&
                (now - 1 - last_act[i]) * 64'd1_000_000_000 <=
                           {32'd0, t_ras_max} * CLOCK_HZ)      // reported once per row
                violation("tRAS_max", i[BANK_W-1:0]);
        // refresh interval: no more than tREFI from one REF to the next
        if (init_done_o && !refi_flag && last_ref != NEVER &&
            (now - last_ref) * 64'd1_000_000_000 > {32'd0, t_refi} * CLOCK_HZ) begin
            violation("tREFI", 0);
            refi_flag <= 1'b1;
        end
        if (cke && !csn && cmd != NOP) begin
            if (!ok(now, 0, T_INIT_NS))
                violation("power_up", 0);
            if (!ok(now, last_mrs, t_mrd))
                violation("tMRD", ba);
            if (!ok(now, last_ref, t_rfc))
                violation("tRFC", ba);
            if (cmd != PRE && cmd != REF && !init_done_o && !(cmd == MRS))
                violation("before_init", ba);
            case (cmd)
                ACT: begin
                    if (open[ba]) violation("act_open", ba);
                    if (!ok(now, last_pre[ba], t_rp)) violation("tRP", ba);
                    if (!ok(now, last_act[ba], t_rc)) violation("tRC", ba);
                    if (last_act_bank != ba && !ok(now, last_act_any, t_rrd))
                        violation("tRRD", ba);
                    if ((a >> RBITS) != 0) violation("storage", ba);
                    open[ba] <= 1'b1;
                    row[ba] <= a;
                    last_act[ba] <= now;
                    last_act_any <= now;
                    last_act_bank <= ba;
                end
                RD, WR: begin
                    if (!open[ba]) violation("rw_closed", ba);
                    if (!ok(now, last_act[ba], t_rcd)) violation("tRCD", ba);
                    if (last_rw != NEVER && now - last_rw < bl) violation("burst_cut", ba);
                    if (a[10]) violation("auto_pre", ba);     // not modelled
                    col = a[COL_W-1:0];
                    last_rw <= now;
                    rw_bank <= ba;
                    rw_is_read <= (cmd == RD);
                    if (cmd == RD) begin
                        for (j = 0; j < bl; j = j + 1) begin
                            dl_v[cas - 1 + j] <= 1'b1;
                            dl_d[cas - 1 + j] <= mem[maddr(row[ba], ba, bcol(col, j))];
                        end
                    end else begin
                        if (!dq_oe_i) violation("wr_undriven", ba);
                        if (!dqm[0]) mem[maddr(row[ba], ba, col)][7:0]  <= dq_i[7:0];
                        if (!dqm[1]) mem[maddr(row[ba], ba, col)][15:8] <= dq_i[15:8];
                        last_wr[ba] <= now;
                        wr_left <= bl - 1;
                        wr_beat <= 1;
                        wr_start <= col;
                    end
                end
                PRE: begin
                    for (i = 0; i < NB; i = i + 1) begin
                        if (a[10] || ba == i[BANK_W-1:0]) begin
                            if (open[i] && !ok(now, last_act[i], t_ras))
                                violation("tRAS", i[BANK_W-1:0]);
                            if (!ok(now, last_wr[i], t_wr)) violation("tWR", i[BANK_W-1:0]);
                            if (last_rw != NEVER && rw_is_read && rw_bank == i[BANK_W-1:0] &&
                                now - last_rw < bl)
                                violation("pre_cut", i[BANK_W-1:0]);
                            open[i] <= 1'b0;
                            last_pre[i] <= now;
                        end
                    end
                    if (a[10]) pre_all_seen <= 1'b1;
                end
                REF: begin
                    for (i = 0; i < NB; i = i + 1) begin
                        if (open[i]) violation("ref_open", i[BANK_W-1:0]);
                        if (!ok(now, last_pre[i], t_rp)) violation("tRP", i[BANK_W-1:0]);
                        if (!ok(now, last_act[i], t_rc)) violation("tRC", i[BANK_W-1:0]);
                    end
                    if (!pre_all_seen) violation("before_init", 0);
                    last_ref <= now;
                    refi_flag <= 1'b0;
                    refreshes_o <= refreshes_o + 1;
                    if (!mrs_seen) init_refs = init_refs + 1;
                end
                MRS: begin
                    for (i = 0; i < NB; i = i + 1) begin
                        if (open[i]) violation("mrs_open", i[BANK_W-1:0]);
                        if (!ok(now, last_pre[i], t_rp)) violation("tRP", i[BANK_W-1:0]);
                    end
                    if (init_refs < INIT_REFS) violation("before_init", 0);
                    cas = a[6:4];
                    bl = 1 << a[2:0];
                    if ((a[6:4] != 3'd2 && a[6:4] != 3'd3) || a[2:0] > 3'd3 || a[3] || a[9])
                        violation("mode", 0);
                    last_mrs <= now;
                    mrs_seen <= 1'b1;
                    init_done_o <= 1'b1;
                end
                default: violation("command", ba);
            endcase
        end
    end

    // the column of beat k of a sequential burst from start: low bits wrap inside the burst
    function [COL_W-1:0] bcol;
        input [COL_W-1:0] start;
        input integer k;
        reg   [COL_W-1:0] m;
        begin
            m = bl - 1;
            bcol = (start & ~m) | ((start + k) & m);
        end
    endfunction
endmodule
`default_nettype wire
