`default_nettype none
`include "sdram_timing.vh"
// sdram_ctrl: controller for the ULX3S's 16-bit SDR SDRAM, 32-bit word accesses.
//
// The ULX3S carries one x16 SDR SDRAM, 4 banks x 8192 rows: 32 MB parts with 512 columns
// (the board's documented MT48LC16M16A2 / IS42S16160 class, COL_W = 9, the default) or 64 MB
// AS4C32M16SB with 1024 columns (COL_W = 10). Pins: constraints/ulx3s.lpf, SDRAM section
// (sites from the board's published constraint file, emard/ulx3s doc/constraints/ulx3s_v20.lpf,
// "ram" sheet). Default timings are the -7 speed grade of the Alliance AS4C32M16SB datasheet
// (Rev 1.0, June 2016, Table 16): tRC 63 ns, tRFC 63 ns, tRCD 21 ns, tRP 21 ns, tRRD 14 ns,
// tMRD 14 ns, tRAS 42 ns (max 120 us), tWR 14 ns, tCK >= 10 ns at CL 2 and >= 7 ns at CL 3,
// tREFI 7.8 us (8192 refreshes per 64 ms); power-up: 200 us of NOPs, precharge all, auto
// refreshes, mode register set. Every timing is a parameter in ns, converted to clocks of
// CLOCK_HZ (rounded up) at elaboration; the clock is checked against tCK for the CAS latency.
//
// Word address {row, bank, column/2}: consecutive words stay in one row (row hits), the word
// after a row's last goes to the next bank (bank interleave). A word is a burst of two beats
// (burst length 2, sequential): low halfword at the even column, high at the odd one. Open-row
// policy: a row stays open until a request needs another row in its bank or refresh closes
// all. Auto-refresh every T_REFI_NS less REF_SLACK clocks, before the next request.
//
// Requests (valid/ready): req_addr_i (word address), req_write_i, req_wdata_i, req_mask_i
// (byte enables, 1 = write that byte). A write has no response. Reads return rsp_rdata_o in
// request order on a valid/ready port; up to RSP_DEPTH reads may be outstanding (issued to the
// SDRAM or waiting in the response FIFO), so rsp_ready_i low never stalls a burst on the pins:
// a read is issued only when its response has a FIFO slot. Drive: hold a request until
// req_ready_o; take a response on rsp_valid_o && rsp_ready_i. req_ready_o does not depend on
// req_valid_i. init_done_o rises after the power-up sequence; requests wait until then.
//
// Pins: the controller's outputs are registers (put them in the I/O flops); sdram_dq_i is
// registered once inside (the input flop), so read data is taken CAS + 1 + RD_DELAY clocks
// after the READ command leaves. RD_DELAY adds input stages for a board whose SDRAM clock is
// phase-shifted by the PLL (0 with the clock in phase, as in the simulation model).
// The bidirectional DQ pins are split: sdram_dq_o / sdram_dq_oe_o / sdram_dq_i (the board top
// puts a tristate buffer on them).
module sdram_ctrl #(
    parameter integer CLOCK_HZ    = 50_000_000,
    parameter integer CAS         = 2,          // CAS latency, 2 or 3
    parameter integer ROW_W       = 13,
    parameter integer COL_W       = 9,          // 9: 32 MB parts; 10: AS4C32M16SB (64 MB)
    parameter integer BANK_W      = 2,
    parameter integer T_RCD_NS    = `SDRAM_T_RCD_NS,
    parameter integer T_RP_NS     = `SDRAM_T_RP_NS,
    parameter integer T_RAS_NS    = `SDRAM_T_RAS_NS,
    parameter integer T_RC_NS     = `SDRAM_T_RC_NS,
    parameter integer T_RRD_NS    = `SDRAM_T_RRD_NS,
    parameter integer T_WR_NS     = `SDRAM_T_WR_NS,
    parameter integer T_RFC_NS    = `SDRAM_T_RFC_NS,
    parameter integer T_MRD_NS    = `SDRAM_T_MRD_NS,
    parameter integer T_CK_CL2_NS = 10,         // minimum clock period at CAS 2
    parameter integer T_CK_CL3_NS = 7,          // minimum clock period at CAS 3
    parameter integer T_REFI_NS   = `SDRAM_T_REFI_NS,
    parameter integer T_INIT_NS   = `SDRAM_T_INIT_NS,    // power-up NOP time
    parameter integer INIT_REFS   = 8,          // auto refreshes before the mode register set
    parameter integer REF_SLACK   = 32,         // clocks the refresh may wait for a bank
    parameter integer RSP_DEPTH   = 8,          // outstanding reads; a power of two >= 2
    parameter integer RD_DELAY    = 0,          // extra read input stages (clock phase)
    parameter integer ADDR_W      = ROW_W + BANK_W + COL_W - 1
) (
    input  wire              clk,
    input  wire              rst,               // synchronous, active high: restarts init
    output wire              init_done_o,
    // requests
    input  wire              req_valid_i,
    output wire              req_ready_o,
    input  wire [ADDR_W-1:0] req_addr_i,        // 32-bit word address
    input  wire              req_write_i,
    input  wire [31:0]       req_wdata_i,
    input  wire [3:0]        req_mask_i,        // byte enables of a write
    // read responses, in request order
    output wire              rsp_valid_o,
    input  wire              rsp_ready_i,
    output wire [31:0]       rsp_rdata_o,
    // SDRAM pins
    output wire [ROW_W+BANK_W+6:0] sdram_cmd_o,  // {dqm, a, ba, csn, rasn, casn, wen, cke}
    output wire [15:0]       sdram_dq_o,
    output wire              sdram_dq_oe_o,
    input  wire [15:0]       sdram_dq_i
);
    // ---------------------------------------------------------------- clocks from ns
    function integer ns2ck;                     // ceil(ns * CLOCK_HZ / 1e9), at least 1
        input integer ns;
        reg [63:0] p;
        begin
            p = {32'd0, ns};
            p = (p * CLOCK_HZ + 64'd999_999_999) / 64'd1_000_000_000;
            ns2ck = (p == 0) ? 1 : p[31:0];
        end
    endfunction

    function integer ns2ck_floor;               // floor(ns * CLOCK_HZ / 1e9)
        input integer ns;
        reg [63:0] p;
        begin
            p = {32'd0, ns};
            p = (p * CLOCK_HZ) / 64'd1_000_000_000;
            ns2ck_floor = p[31:0];
        end
    endfunction

    localparam integer BL      = 2;             // burst length: one 32-bit word
    localparam integer NB      = 1 << BANK_W;
    localparam integer C_RCD   = ns2ck(T_RCD_NS);
    localparam integer C_RP    = ns2ck(T_RP_NS);
    localparam integer C_RAS   = ns2ck(T_RAS_NS);
    localparam integer C_RC    = ns2ck(T_RC_NS);
    localparam integer C_RRD   = ns2ck(T_RRD_NS);
    localparam integer C_WR    = ns2ck(T_WR_NS);
    localparam integer C_RFC   = ns2ck(T_RFC_NS);
    localparam integer C_MRD   = ns2ck(T_MRD_NS);
    localparam integer C_INIT  = ns2ck(T_INIT_NS);
    localparam integer C_REFI  = ns2ck_floor(T_REFI_NS) - REF_SLACK;
    localparam integer TW      = 8;             // bank/bus timer width (clocks up to 255)
    localparam integer WW      = $clog2(C_INIT + 1) + 1;   // wait counter width
    localparam integer RSP_AW  = $clog2(RSP_DEPTH);
    localparam integer RD_TAP  = CAS + 2 + RD_DELAY;       // rd_sr position of the high beat
    localparam integer SR_W    = RD_TAP + 1;

    generate
        if (CAS != 2 && CAS != 3) begin : g_bad_cas
            rtunit_param_error_sdram_ctrl_cas u_err ();
        end
        if ((CAS == 2 && CLOCK_HZ > 1_000_000_000 / T_CK_CL2_NS) ||
            (CAS == 3 && CLOCK_HZ > 1_000_000_000 / T_CK_CL3_NS)) begin : g_bad_clock
            rtunit_param_error_sdram_ctrl_clock_too_fast_for_cas u_err ();
        end
        if (COL_W < 2 || COL_W > 10 || ROW_W < 11 || ROW_W > 13 || BANK_W < 1) begin : g_bad_geom
            rtunit_param_error_sdram_ctrl_geometry u_err ();
        end
        if (RSP_DEPTH < 2 || (1 << RSP_AW) != RSP_DEPTH) begin : g_bad_rsp
            rtunit_param_error_sdram_ctrl_rsp_depth u_err ();
        end
        if (C_RC > 250 || C_RFC > 250 || C_RAS + C_RP > 250 || BL + C_WR > 250) begin : g_bad_t
            rtunit_param_error_sdram_ctrl_timing_too_long u_err ();
        end
        if (C_REFI < 4 * (C_RAS + C_WR + C_RP + C_RFC) || C_REFI > 65535) begin : g_bad_refi
            rtunit_param_error_sdram_ctrl_refresh_interval u_err ();
        end
        if (RD_DELAY < 0 || INIT_REFS < 2 || INIT_REFS > 15 ||
            REF_SLACK < C_RAS + C_WR + C_RP + BL) begin : g_bad_p
            rtunit_param_error_sdram_ctrl_params u_err ();
        end
    endgenerate

    // ---------------------------------------------------------------- commands {ras,cas,we}
    localparam [2:0] CMD_NOP = 3'b111, CMD_ACT = 3'b011, CMD_RD = 3'b101, CMD_WR = 3'b100,
                     CMD_PRE = 3'b010, CMD_REF = 3'b001, CMD_MRS = 3'b000;
    // mode register: burst length 2, sequential, CAS latency, burst writes
    localparam [ROW_W-1:0] MODE = {{(ROW_W - 7){1'b0}}, CAS[2:0], 4'b0001};

    // ---------------------------------------------------------------- states
    localparam [2:0] S_POWERUP = 3'd0, S_INIT_PRE = 3'd1, S_INIT_REF = 3'd2, S_INIT_MRS = 3'd3,
                     S_WAIT = 3'd4, S_RUN = 3'd5, S_REF_PRE = 3'd6, S_REF = 3'd7;

    reg  [2:0]        state_q, state_d, after_q, after_d;   // after_q: state after S_WAIT
    reg  [WW-1:0]     wait_q, wait_d;
    reg  [3:0]        nref_q, nref_d;
    reg  [15:0]       refi_q, refi_d;           // clocks to the next refresh
    reg               ref_due_q, ref_due_d;
    reg               done_q, done_d;

    // request register
    reg               cur_v_q, cur_v_d;
    reg  [ADDR_W-1:0] cur_addr_q;
    reg               cur_wr_q;
    reg  [31:0]       cur_wdata_q;
    reg  [3:0]        cur_mask_q;

    // bank state and timers (clocks until the command is allowed: 0 = now)
    reg  [NB-1:0]     open_q, open_d;
    reg  [ROW_W-1:0]  row_q [0:NB-1];
    reg  [TW-1:0]     t_act_q [0:NB-1];
    reg  [TW-1:0]     t_rw_q  [0:NB-1];
    reg  [TW-1:0]     t_pre_q [0:NB-1];
    reg  [TW-1:0]     t_rrd_q, t_rd_q, t_wr_q;

    // pins
    reg  [2:0]        cmd_q, cmd_d;
    reg  [BANK_W-1:0] ba_q, ba_d;
    reg  [ROW_W-1:0]  a_q, a_d;
    reg  [1:0]        dqm_q, dqm_d;
    reg  [15:0]       dq_q, dq_d;
    reg               oe_q, oe_d;
    reg  [15:0]       wr_hi_q, wr_hi_d;         // second write beat
    reg  [1:0]        wr_hi_m_q, wr_hi_m_d;
    reg               wr_beat2_q, wr_beat2_d;
    reg               cke_q;                    // low in reset: the SDRAM ignores the pins

    // read return
    reg  [15:0]       din_q [0:RD_DELAY];       // input flop(s)
    reg  [SR_W-1:0]   rd_sr_q;
    reg  [15:0]       rd_lo_q;
    reg  [RSP_AW:0]   inflight_q;               // reads issued, response not yet in the FIFO

    wire [RSP_AW:0]   fifo_count;
    wire              fifo_in_ready;

    // ---------------------------------------------------------------- decode
    wire [COL_W-2:0]  cur_colw = cur_addr_q[COL_W-2:0];
    wire [BANK_W-1:0] cur_bank = cur_addr_q[COL_W-1 +: BANK_W];
    wire [ROW_W-1:0]  cur_row  = cur_addr_q[COL_W-1+BANK_W +: ROW_W];
    wire              bank_open = open_q[cur_bank];
    wire              row_hit   = bank_open && row_q[cur_bank] == cur_row;
    wire [ROW_W-1:0]  col_addr  = {{(ROW_W - COL_W){1'b0}}, cur_colw, 1'b0};   // A10 = 0
    wire              rd_credit = ({1'b0, inflight_q} + {1'b0, fifo_count}) <
                                  RSP_DEPTH[RSP_AW+1:0];

    integer b;
    reg all_pre_ok, all_act_ok;
    always @* begin
        all_pre_ok = 1'b1;
        all_act_ok = 1'b1;
        for (b = 0; b < NB; b = b + 1) begin
            if (t_pre_q[b] != 0) all_pre_ok = 1'b0;
            if (t_act_q[b] != 0) all_act_ok = 1'b0;
        end
    end

    // the command the run state issues this cycle for the held request
    wire run        = state_q == S_RUN && !ref_due_q && cur_v_q;
    wire issue_rw   = run && row_hit && t_rw_q[cur_bank] == 0 &&
                      (cur_wr_q ? t_wr_q == 0 : (t_rd_q == 0 && rd_credit));
    wire issue_pre  = run && bank_open && !row_hit && t_pre_q[cur_bank] == 0;
    wire issue_act  = run && !bank_open && t_act_q[cur_bank] == 0 && t_rrd_q == 0;
    wire issue_rd   = issue_rw && !cur_wr_q;

    assign req_ready_o = done_q && (!cur_v_q || issue_rw);

    // ---------------------------------------------------------------- control
    always @* begin
        state_d    = state_q;
        after_d    = after_q;
        wait_d     = (wait_q != 0) ? wait_q - 1'b1 : wait_q;
        nref_d     = nref_q;
        refi_d     = (refi_q != 0) ? refi_q - 1'b1 : refi_q;
        ref_due_d  = ref_due_q || (done_q && refi_q == 0);
        done_d     = done_q;
        cur_v_d    = cur_v_q;
        open_d     = open_q;
        cmd_d      = CMD_NOP;
        ba_d       = ba_q;
        a_d        = a_q;
        dqm_d      = 2'b00;
        dq_d       = dq_q;
        oe_d       = 1'b0;
        wr_hi_d    = wr_hi_q;
        wr_hi_m_d  = wr_hi_m_q;
        wr_beat2_d = 1'b0;
        if (wr_beat2_q) begin                   // second beat of a write
            dq_d  = wr_hi_q;
            dqm_d = wr_hi_m_q;
            oe_d  = 1'b1;
        end
        if (req_valid_i && req_ready_o)
            cur_v_d = 1'b1;
        else if (issue_rw)
            cur_v_d = 1'b0;
        case (state_q)
            S_POWERUP: begin
                if (wait_q == 0) begin
                    state_d = S_INIT_PRE;
                end
            end
            S_INIT_PRE: begin                   // precharge all
                cmd_d   = CMD_PRE;
                a_d     = {ROW_W{1'b0}};
                a_d[10] = 1'b1;
                wait_d  = C_RP[WW-1:0] - 1'b1;
                nref_d  = 4'd0;
                state_d = S_WAIT;
                after_d = S_INIT_REF;
            end
            S_INIT_REF: begin
                cmd_d   = CMD_REF;
                wait_d  = C_RFC[WW-1:0] - 1'b1;
                nref_d  = nref_q + 1'b1;
                state_d = S_WAIT;
                after_d = (nref_q + 1'b1 == INIT_REFS[3:0]) ? S_INIT_MRS : S_INIT_REF;
            end
            S_INIT_MRS: begin
                cmd_d   = CMD_MRS;
                ba_d    = {BANK_W{1'b0}};
                a_d     = MODE;
                wait_d  = C_MRD[WW-1:0] - 1'b1;
                state_d = S_WAIT;
                after_d = S_RUN;
            end
            S_WAIT: begin
                if (wait_q == 0) begin
                    state_d = after_q;
                    if (after_q == S_RUN) begin
                        done_d    = 1'b1;
                        ref_due_d = 1'b0;
                        refi_d    = C_REFI[15:0];
                    end
                end
            end
            S_RUN: begin
                if (ref_due_q) begin
                    state_d = S_REF_PRE;
                end else if (issue_rw) begin
                    cmd_d = cur_wr_q ? CMD_WR : CMD_RD;
                    ba_d  = cur_bank;
                    a_d   = col_addr;
                    if (cur_wr_q) begin
                        dq_d       = cur_wdata_q[15:0];
                        dqm_d      = ~cur_mask_q[1:0];
                        oe_d       = 1'b1;
                        wr_hi_d    = cur_wdata_q[31:16];
                        wr_hi_m_d  = ~cur_mask_q[3:2];
                        wr_beat2_d = 1'b1;
                    end
                end else if (issue_pre) begin
                    cmd_d   = CMD_PRE;
                    ba_d    = cur_bank;
                    a_d     = {ROW_W{1'b0}};
                    open_d[cur_bank] = 1'b0;
                end else if (issue_act) begin
                    cmd_d   = CMD_ACT;
                    ba_d    = cur_bank;
                    a_d     = cur_row;
                    open_d[cur_bank] = 1'b1;
                end
            end
            S_REF_PRE: begin                    // close every bank, then refresh
                if (all_pre_ok && !wr_beat2_q) begin
                    cmd_d   = CMD_PRE;
                    a_d     = {ROW_W{1'b0}};
                    a_d[10] = 1'b1;
                    open_d  = {NB{1'b0}};
                    state_d = S_REF;
                end
            end
            S_REF: begin
                if (all_act_ok) begin
                    cmd_d     = CMD_REF;
                    ref_due_d = 1'b0;
                    refi_d    = C_REFI[15:0];
                    state_d   = S_RUN;
                end
            end
            default: state_d = S_POWERUP;
        endcase
    end

    // timers: each command loads "clocks until the next allowed command" minus one
    function [TW-1:0] tmax;                     // max(decremented timer, load)
        input [TW-1:0] t;
        input integer load;                     // clocks from this command (>= 1)
        reg   [TW-1:0] dec;
        begin
            dec  = (t != 0) ? t - 1'b1 : t;
            tmax = (load - 1 > dec) ? load[TW-1:0] - 1'b1 : dec;
        end
    endfunction

    function [TW-1:0] tdec;
        input [TW-1:0] t;
        begin
            tdec = (t != 0) ? t - 1'b1 : t;
        end
    endfunction

    wire is_act = cmd_d == CMD_ACT, is_pre = cmd_d == CMD_PRE, is_rd = cmd_d == CMD_RD,
         is_wr = cmd_d == CMD_WR, is_ref = cmd_d == CMD_REF;
    wire pre_all = is_pre && a_d[10];

    integer k;
    always @(posedge clk) begin
        if (rst) begin
            for (k = 0; k < NB; k = k + 1) begin
                t_act_q[k] <= {TW{1'b0}};
                t_rw_q[k]  <= {TW{1'b0}};
                t_pre_q[k] <= {TW{1'b0}};
                row_q[k]   <= {ROW_W{1'b0}};
            end
            t_rrd_q <= {TW{1'b0}};
            t_rd_q  <= {TW{1'b0}};
            t_wr_q  <= {TW{1'b0}};
        end else begin
            for (k = 0; k < NB; k = k + 1) begin
                if ((is_act || is_pre || is_rd || is_wr) && !pre_all && ba_d != k[BANK_W-1:0]) begin
                    t_act_q[k] <= tdec(t_act_q[k]);
                    t_rw_q[k]  <= tdec(t_rw_q[k]);
                    t_pre_q[k] <= tdec(t_pre_q[k]);
                end else if (is_act) begin
                    t_act_q[k] <= tmax(t_act_q[k], C_RC);
                    t_rw_q[k]  <= tmax(t_rw_q[k], C_RCD);
                    t_pre_q[k] <= tmax(t_pre_q[k], C_RAS);
                    row_q[k]   <= a_d;
                end else if (is_pre) begin
                    t_act_q[k] <= tmax(t_act_q[k], C_RP);
                    t_rw_q[k]  <= tdec(t_rw_q[k]);
                    t_pre_q[k] <= tdec(t_pre_q[k]);
                end else if (is_rd) begin
                    t_act_q[k] <= tdec(t_act_q[k]);
                    t_rw_q[k]  <= tdec(t_rw_q[k]);
                    t_pre_q[k] <= tmax(t_pre_q[k], BL);
                end else if (is_wr) begin
                    t_act_q[k] <= tdec(t_act_q[k]);
                    t_rw_q[k]  <= tdec(t_rw_q[k]);
                    t_pre_q[k] <= tmax(t_pre_q[k], BL + C_WR);
                end else if (is_ref) begin
                    t_act_q[k] <= tmax(t_act_q[k], C_RFC);
                    t_rw_q[k]  <= tdec(t_rw_q[k]);
                    t_pre_q[k] <= tdec(t_pre_q[k]);
                end else begin
                    t_act_q[k] <= tdec(t_act_q[k]);
                    t_rw_q[k]  <= tdec(t_rw_q[k]);
                    t_pre_q[k] <= tdec(t_pre_q[k]);
                end
            end
            t_rrd_q <= is_act ? tmax(t_rrd_q, C_RRD) : tdec(t_rrd_q);
            // bus turnaround: reads and writes back to back every BL clocks; a write after a
            // read waits until the read data has left the bus, plus one idle clock
            t_rd_q  <= (is_rd || is_wr) ? tmax(t_rd_q, BL) : tdec(t_rd_q);
            t_wr_q  <= is_rd ? tmax(t_wr_q, CAS + BL + 1 + RD_DELAY) :
                       is_wr ? tmax(t_wr_q, BL) : tdec(t_wr_q);
        end
    end

    integer s;
    always @(posedge clk) begin
        din_q[0] <= sdram_dq_i;
        for (s = 1; s <= RD_DELAY; s = s + 1)
            din_q[s] <= din_q[s - 1];
        if (rd_sr_q[RD_TAP - 1])
            rd_lo_q <= din_q[RD_DELAY];
        if (req_valid_i && req_ready_o) begin
            cur_addr_q  <= req_addr_i;
            cur_wr_q    <= req_write_i;
            cur_wdata_q <= req_wdata_i;
            cur_mask_q  <= req_mask_i;
        end
        ba_q      <= ba_d;
        a_q       <= a_d;
        dq_q      <= dq_d;
        wr_hi_q   <= wr_hi_d;
        wr_hi_m_q <= wr_hi_m_d;
        dqm_q     <= dqm_d;
    end

    wire rsp_push = rd_sr_q[RD_TAP];
    always @(posedge clk) begin
        if (rst) begin
            state_q    <= S_POWERUP;
            after_q    <= S_POWERUP;
            wait_q     <= C_INIT[WW-1:0];
            nref_q     <= 4'd0;
            refi_q     <= 16'd0;
            ref_due_q  <= 1'b0;
            done_q     <= 1'b0;
            cur_v_q    <= 1'b0;
            open_q     <= {NB{1'b0}};
            cmd_q      <= CMD_NOP;
            cke_q      <= 1'b0;
            oe_q       <= 1'b0;
            wr_beat2_q <= 1'b0;
            rd_sr_q    <= {SR_W{1'b0}};
            inflight_q <= {(RSP_AW + 1){1'b0}};
        end else begin
            state_q    <= state_d;
            after_q    <= after_d;
            wait_q     <= wait_d;
            nref_q     <= nref_d;
            refi_q     <= refi_d;
            ref_due_q  <= ref_due_d;
            done_q     <= done_d;
            cur_v_q    <= cur_v_d;
            open_q     <= open_d;
            cmd_q      <= cmd_d;
            cke_q      <= 1'b1;
            oe_q       <= oe_d;
            wr_beat2_q <= wr_beat2_d;
            rd_sr_q    <= {rd_sr_q[SR_W-2:0], issue_rd};
            if (issue_rd && !rsp_push)
                inflight_q <= inflight_q + 1'b1;
            else if (!issue_rd && rsp_push)
                inflight_q <= inflight_q - 1'b1;
        end
    end

    sync_fifo #(.WIDTH(32), .DEPTH(RSP_DEPTH)) u_rsp (
        .clk        (clk),
        .rst        (rst),
        .in_valid_i (rsp_push),
        .in_ready_o (fifo_in_ready),
        .in_data_i  ({din_q[RD_DELAY], rd_lo_q}),
        .out_valid_o(rsp_valid_o),
        .out_ready_i(rsp_ready_i),
        .out_data_o (rsp_rdata_o),
        .count_o    (fifo_count)
    );

    assign init_done_o   = done_q;
    // the command pins (sdram_timing.vh): chip always selected, cmd_q = {rasn, casn, wen}
    assign sdram_cmd_o   = {dqm_q, a_q, ba_q, 1'b0, cmd_q, cke_q};
    assign sdram_dq_o    = dq_q;
    assign sdram_dq_oe_o = oe_q;

    // never low on a push: a read is issued only with a free FIFO slot (rd_credit)
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = fifo_in_ready;
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
