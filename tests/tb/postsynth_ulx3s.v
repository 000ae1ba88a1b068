`default_nettype none
// postsynth_ulx3s: the post-synthesis netlist of ulx3s_top behind the simulator harness's
// port list (that of rtunit_top), for tests/system/test_postsynth.py.
//
// clk drives the 25 MHz oscillator pin; the EHXPLLL model (tests/tb/ecp5/EHXPLLL.v) passes it
// through, so it is the core clock, and its LOCK holds the core in reset for its first
// cycles, as the PLL does on the board. rst drives FIRE1 (btn[1], active high), so the board
// top's own reset synchronizer runs. idle_o is tied low: the netlist does not expose the
// core's idle signal, so the harness clocks continuously. led_o = LEDs 3..0 {busy, link,
// rx overflow, heartbeat}.
//
// SDRAM = 1 (a netlist built with MEM_STYLE 2, the scene in SDRAM: ulx3s-85f) puts the
// cycle-level, timing-checking SDRAM model (sim/sdram_model.v, 32 MB: 4 banks x 8192 rows x
// 512 columns x 16 bits, checking against CLOCK_HZ) on the netlist's sdram_* pins, clocked
// by the sdram_clk pin: the PLL model's CLKOS, the core clock in phase, as in the RTL
// simulation (sim/rtunit_sdram_sim.v; the board's 180-degree lag is not modelled). The
// netlist drives the bidirectional sdram_d through its $_TBUF_ cells (tests/tb/ecp5/TBUF.v),
// the model through its own tristate here; both resolve on one net, which feeds the model's
// dq_i and the netlist's input side. The model's dq_oe_i (its bus-conflict and write-data
// checks) is the netlist's own tristate enable: the test finds the one net on the E inputs of
// the netlist's $_TBUF_ cells and passes its hierarchical name as the macro
// POSTSYNTH_SDRAM_OE (-DPOSTSYNTH_SDRAM_OE=u_board.NET). Any SDRAM timing or protocol
// violation stops the simulation ($fatal; the model prints which on stdout), so the host
// sees a dead link, not wrong data. SDRAM = 0 leaves the SDRAM pins open (block-RAM builds
// hold CKE low).
module postsynth_ulx3s #(
    // the harness's UART bit time; the netlist has its own baked in (config.BOARDS), which
    // the test passes here - build_sim always sets it
    // verilator lint_off UNUSEDPARAM
    parameter integer CLKS_PER_BIT = 10,
    // verilator lint_on UNUSEDPARAM
    parameter integer SDRAM        = 0,          // 1: the SDRAM model on the SDRAM pins
    parameter integer CLOCK_HZ     = 30000000    // the netlist's core clock (SDRAM timing)
) (
    input  wire       clk,
    input  wire       rst,
    input  wire       uart_rx_i,
    output wire       uart_tx_o,
    output wire       idle_o,
    output wire [3:0] led_o
);
    wire [7:0]  led;
    wire        sd_clk, cke, csn, rasn, casn, wen;
    wire [1:0]  ba, dqm;
    wire [12:0] a;
    wire [15:0] dq;

    ulx3s_top u_board (
        .clk_25mhz(clk), .ftdi_txd(uart_rx_i), .ftdi_rxd(uart_tx_o), .btn(rst), .led(led),
        .sdram_clk(sd_clk), .sdram_cke(cke), .sdram_csn(csn), .sdram_rasn(rasn),
        .sdram_casn(casn), .sdram_wen(wen), .sdram_ba(ba), .sdram_a(a), .sdram_dqm(dqm),
        .sdram_d(dq)
    );

    generate
        if (SDRAM != 0) begin : g_sdram
            wire        mdl_oe, mdl_init;
            wire [15:0] mdl_dq;
            wire [31:0] errors, refreshes;
`ifdef POSTSYNTH_SDRAM_OE
            wire ctl_oe = `POSTSYNTH_SDRAM_OE ;
`else
            postsynth_ulx3s_error_sdram_needs_postsynth_sdram_oe u_err ();
            wire ctl_oe = 1'b0;
`endif
            assign dq = mdl_oe ? mdl_dq : 16'bz;

            sdram_model #(.CLOCK_HZ(CLOCK_HZ), .ROW_W(13), .COL_W(9), .BANK_W(2),
                          .MEM_AW(24)) u_sdram (
                .clk(sd_clk), .cke(cke), .csn(csn), .rasn(rasn), .casn(casn), .wen(wen),
                .ba(ba), .a(a), .dqm(dqm), .dq_i(dq), .dq_oe_i(ctl_oe), .dq_o(mdl_dq),
                .dq_oe_o(mdl_oe), .errors_o(errors), .refreshes_o(refreshes),
                .init_done_o(mdl_init)
            );

            always @(posedge sd_clk) begin
                if (errors != 0)
                    $fatal(1, "postsynth_ulx3s: SDRAM timing/protocol violation (sdram_model)");
            end
            // verilator lint_off UNUSEDSIGNAL
            wire unused_sd = &{1'b0, mdl_init, refreshes};
            // verilator lint_on UNUSEDSIGNAL
        end else begin : g_no_sdram
            // verilator lint_off UNUSEDSIGNAL
            wire unused_sd = &{1'b0, sd_clk, cke, csn, rasn, casn, wen, ba, a, dqm, dq};
            // verilator lint_on UNUSEDSIGNAL
        end
    endgenerate

    assign idle_o = 1'b0;
    assign led_o  = led[3:0];

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, led[7:4]};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
