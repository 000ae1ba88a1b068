`default_nettype none
`include "sdram_timing.vh"
// rtunit_sdram_sim: the simulated SDRAM board - rtunit_top in MEM_STYLE 2 with the
// cycle-level, timing-checking SDRAM model (sim/sdram_model.v, 32 MB: 4 banks x 8192 rows x
// 512 columns x 16 bits) on its SDRAM pins, behind the rtunit_top ports the Verilator harness
// (sim/sim_main.cpp) drives. Any SDRAM timing or protocol violation stops the simulation
// ($fatal; the model prints which on stdout), so a host sees a dead link, not wrong data.
// Parameters: those of rtunit_top the board configurations set (rtunit.config.Board).
module rtunit_sdram_sim #(
    parameter integer CLKS_PER_BIT  = 4,
    parameter integer CLOCK_HZ      = 30000000,
    parameter integer BAUD          = 3000000,
    parameter integer EXP_W         = 8,
    parameter integer MAN_W         = 23,
    parameter integer INTERSECTOR   = 0,
    parameter integer QBOX          = 0,
    parameter [127:0] NAME          = "fp32-mt",
    parameter integer NODE_CAP      = 131071,
    parameter integer TRI_CAP       = 393216,
    parameter integer RAY_QUEUE     = 32,
    parameter integer RAY_FIFO      = 1,
    parameter integer HIT_QUEUE     = 32,
    parameter integer STACK_DEPTH   = 32,
    parameter integer TRI_RF        = 0,
    parameter integer MEM_STYLE     = 2,
    parameter integer MEMCRC        = 1,
    parameter integer SD_NODE_LINES = 512,
    parameter integer SD_TRI_LINES  = 512,
    parameter integer SD_NODE_PIN   = 256,
    parameter integer SD_TRI_PIN    = 0,
    parameter integer SD_MISSES     = 4,
    parameter integer SD_NODE_WORDS = 0,
    parameter integer VTX_CAP       = 0,
    parameter integer SD_VTX_LINES  = 512
) (
    input  wire       clk,
    input  wire       rst,
    input  wire       uart_rx_i,
    output wire       uart_tx_o,
    output wire       idle_o,
    output wire [3:0] led_o
);
    generate
        if (MEM_STYLE != 2) begin : g_bad_style
            rtunit_param_error_rtunit_sdram_sim_needs_mem_style_2 u_err ();
        end
    endgenerate

    wire        cke, csn, rasn, casn, wen, ctl_oe, mdl_oe, mdl_init;
    wire [1:0]  ba, dqm;
    wire [12:0] a;
    wire [`SDRAM_CMD_W-1:0] cmd;  // the command bus: {dqm, a, ba, csn, rasn, casn, wen, cke}
    wire [15:0] ctl_dq, mdl_dq;
    wire [31:0] errors, refreshes;

    rtunit_top #(
        .CLKS_PER_BIT(CLKS_PER_BIT), .CLOCK_HZ(CLOCK_HZ), .BAUD(BAUD), .EXP_W(EXP_W),
        .MAN_W(MAN_W), .INTERSECTOR(INTERSECTOR), .QBOX(QBOX), .NAME(NAME),
        .NODE_CAP(NODE_CAP), .TRI_CAP(TRI_CAP), .RAY_QUEUE(RAY_QUEUE), .RAY_FIFO(RAY_FIFO),
        .HIT_QUEUE(HIT_QUEUE), .STACK_DEPTH(STACK_DEPTH), .TRI_RF(TRI_RF),
        .MEM_STYLE(MEM_STYLE), .MEMCRC(MEMCRC),
        .SD_NODE_LINES(SD_NODE_LINES), .SD_TRI_LINES(SD_TRI_LINES),
        .SD_NODE_PIN(SD_NODE_PIN), .SD_TRI_PIN(SD_TRI_PIN), .SD_MISSES(SD_MISSES),
        .SD_NODE_WORDS(SD_NODE_WORDS), .VTX_CAP(VTX_CAP), .SD_VTX_LINES(SD_VTX_LINES)
    ) u_top (
        .clk(clk), .rst(rst), .uart_rx_i(uart_rx_i), .uart_tx_o(uart_tx_o),
        .idle_o(idle_o), .led_o(led_o),
        .sdram_cmd_o(cmd), .sdram_dq_o(ctl_dq), .sdram_dq_oe_o(ctl_oe), .sdram_dq_i(mdl_dq)
    );
    assign {dqm, a, ba, csn, rasn, casn, wen, cke} = cmd;     // rtl/mem/sdram_timing.vh

    sdram_model #(.CLOCK_HZ(CLOCK_HZ), .ROW_W(13), .COL_W(9), .BANK_W(2), .MEM_AW(24)) u_sdram (
        .clk(clk), .cke(cke), .csn(csn), .rasn(rasn), .casn(casn), .wen(wen), .ba(ba), .a(a),
        .dqm(dqm), .dq_i(ctl_dq), .dq_oe_i(ctl_oe), .dq_o(mdl_dq), .dq_oe_o(mdl_oe),
        .errors_o(errors), .refreshes_o(refreshes), .init_done_o(mdl_init)
    );

    always @(posedge clk) begin
        if (errors != 0)
            $fatal(1, "rtunit_sdram_sim: SDRAM timing/protocol violation (sdram_model)");
    end

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, mdl_oe, mdl_init, refreshes};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
