`default_nettype none
// EHXPLLL: behavioural model of the ECP5 PLL for simulating the ULX3S top's synth_ecp5
// netlist (tests/system/test_postsynth.py). Yosys declares EHXPLLL only as a blackbox.
//
// The simulation has one clock, the core clock: the harness drives it on the board's
// oscillator pin, and CLKOP passes CLKI through, so the netlist runs at the PLL's output
// clock (the board's CLOCK_HZ, 10 clocks per UART bit at 30 MHz / 3 Mbaud on the ULX3S).
// The divider parameters (CLKI_DIV, CLKFB_DIV, CLKOP_DIV) set no frequency here; the board
// top checks them against CLOCK_HZ at elaboration. LOCK rises LOCK_CYCLES CLKI cycles after
// start-up (and after RST falls), so the top's reset-while-unlocked path runs as on the
// board; INTLOCK follows LOCK, REFCLK is CLKI.
//
// Modelled configuration (anything else fails at elaboration): CLKOP enabled and fed back
// (FEEDBK_PATH "CLKOP"); CLKOS, if enabled, at CLKOP's divider, passes CLKI through too (its
// phase is not modelled: the board top uses it only as the SDRAM pins' clock, and
// tests/tb/postsynth_ulx3s.v clocks its SDRAM model with it in phase with the core, as the
// RTL simulation does); CLKOS2/CLKOS3 disabled (held low), no dynamic phase shift
// (DPHASE_SOURCE "DISABLED"), standby disabled. CLKFB, the phase-control inputs, STDBY and
// PLLWAKESYNC are ignored; ENCLKOP gates nothing (it only matters with dynamic clock enable).
module EHXPLLL (
    input  wire CLKI,
    // verilator lint_off UNUSEDSIGNAL
    input  wire CLKFB,
    input  wire PHASESEL1, PHASESEL0, PHASEDIR, PHASESTEP, PHASELOADREG,
    input  wire STDBY, PLLWAKESYNC,
    input  wire ENCLKOP, ENCLKOS, ENCLKOS2, ENCLKOS3,
    // verilator lint_on UNUSEDSIGNAL
    input  wire RST,
    output wire CLKOP, CLKOS, CLKOS2, CLKOS3,
    output wire LOCK, INTLOCK, REFCLK, CLKINTFB
);
    parameter integer CLKI_DIV = 1;
    parameter integer CLKFB_DIV = 1;
    parameter integer CLKOP_DIV = 8;
    parameter integer CLKOS_DIV = 8;
    parameter integer CLKOS2_DIV = 8;
    parameter integer CLKOS3_DIV = 8;
    parameter CLKOP_ENABLE = "ENABLED";
    parameter CLKOS_ENABLE = "DISABLED";
    parameter CLKOS2_ENABLE = "DISABLED";
    parameter CLKOS3_ENABLE = "DISABLED";
    parameter integer CLKOP_CPHASE = 0;
    parameter integer CLKOS_CPHASE = 0;
    parameter integer CLKOS2_CPHASE = 0;
    parameter integer CLKOS3_CPHASE = 0;
    parameter integer CLKOP_FPHASE = 0;
    parameter integer CLKOS_FPHASE = 0;
    parameter integer CLKOS2_FPHASE = 0;
    parameter integer CLKOS3_FPHASE = 0;
    parameter FEEDBK_PATH = "CLKOP";
    parameter OUTDIVIDER_MUXA = "DIVA";
    parameter OUTDIVIDER_MUXB = "DIVB";
    parameter OUTDIVIDER_MUXC = "DIVC";
    parameter OUTDIVIDER_MUXD = "DIVD";
    parameter STDBY_ENABLE = "DISABLED";
    parameter DPHASE_SOURCE = "DISABLED";
    parameter PLLRST_ENA = "DISABLED";
    parameter INTFB_WAKE = "DISABLED";
    // model only: CLKI cycles from start-up (or RST) to LOCK
    parameter integer LOCK_CYCLES = 64;

    generate
        if (CLKOP_ENABLE != "ENABLED" || FEEDBK_PATH != "CLKOP") begin : g_bad_fb
            ehxplll_model_error_clkop_must_be_enabled_and_fed_back u_err();
        end
        if ((CLKOS_ENABLE == "ENABLED" && CLKOS_DIV != CLKOP_DIV) ||
            CLKOS2_ENABLE == "ENABLED" || CLKOS3_ENABLE == "ENABLED") begin : g_bad_clkos
            ehxplll_model_error_secondary_outputs_not_modelled u_err();
        end
        if (DPHASE_SOURCE != "DISABLED" || STDBY_ENABLE != "DISABLED") begin : g_bad_dyn
            ehxplll_model_error_dynamic_phase_or_standby_not_modelled u_err();
        end
        if (CLKI_DIV < 1 || CLKFB_DIV < 1 || CLKOP_DIV < 1 || LOCK_CYCLES < 1) begin : g_bad_div
            ehxplll_model_error_divider_below_one u_err();
        end
    endgenerate

    localparam integer CW = $clog2(LOCK_CYCLES + 1);
    reg [CW-1:0] lock_cnt_q = {CW{1'b0}};
    reg          lock_q = 1'b0;
    localparam [CW-1:0] LOCK_LAST = LOCK_CYCLES - 1;

    always @(posedge CLKI) begin
        if (RST) begin
            lock_cnt_q <= {CW{1'b0}};
            lock_q     <= 1'b0;
        end else if (!lock_q) begin
            lock_cnt_q <= lock_cnt_q + 1'b1;
            lock_q     <= (lock_cnt_q == LOCK_LAST);
        end
    end

    assign CLKOP    = CLKI;
    assign CLKOS    = (CLKOS_ENABLE == "ENABLED") ? CLKI : 1'b0;
    assign CLKOS2   = 1'b0;
    assign CLKOS3   = 1'b0;
    assign CLKINTFB = CLKI;
    assign REFCLK   = CLKI;
    assign LOCK     = lock_q;
    assign INTLOCK  = lock_q;
endmodule
`default_nettype wire
