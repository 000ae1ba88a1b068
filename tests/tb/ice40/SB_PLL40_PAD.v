`default_nettype none
// SB_PLL40_PAD: behavioural model of the iCE40 PLL (pad input) for simulating the iCEBreaker
// top's synth_ice40 netlist (tests/system/test_postsynth.py). Yosys's ice40 cells_sim.v declares
// SB_PLL40_PAD only as a blackbox; the test lists this file before it, and Verilator keeps
// the first declaration of a module (MODDUP).
//
// The simulation has one clock, the core clock: the harness drives it on the oscillator pin
// and PLLOUTGLOBAL / PLLOUTCORE pass PACKAGEPIN through, so the netlist runs at the PLL's
// output clock (the board's CLOCK_HZ; its clocks per UART bit are what the harness uses). The
// divider parameters (DIVR, DIVF, DIVQ) set no frequency here; the board top checks them
// against CLOCK_HZ at elaboration. LOCK rises LOCK_CYCLES cycles after start-up (and after
// RESETB rises), so the top's reset-while-unlocked path runs as on the board.
//
// Modelled configuration (anything else fails at elaboration): FEEDBACK_PATH "SIMPLE",
// PLLOUT_SELECT "GENCLK", not bypassed. EXTFEEDBACK, DYNAMICDELAY, LATCHINPUTVALUE and the
// SPI-like SDI / SCLK are ignored; SDO is low.
module SB_PLL40_PAD (
    input  wire       PACKAGEPIN,
    output wire       PLLOUTCORE,
    output wire       PLLOUTGLOBAL,
    // verilator lint_off UNUSEDSIGNAL
    input  wire       EXTFEEDBACK,
    input  wire [7:0] DYNAMICDELAY,
    input  wire       LATCHINPUTVALUE,
    input  wire       SDI,
    input  wire       SCLK,
    // verilator lint_on UNUSEDSIGNAL
    output wire       LOCK,
    input  wire       BYPASS,
    input  wire       RESETB,
    output wire       SDO
);
    // verilator lint_off UNUSEDPARAM
    parameter FEEDBACK_PATH = "SIMPLE";
    parameter DELAY_ADJUSTMENT_MODE_FEEDBACK = "FIXED";
    parameter DELAY_ADJUSTMENT_MODE_RELATIVE = "FIXED";
    parameter SHIFTREG_DIV_MODE = 1'b0;
    parameter FDA_FEEDBACK = 4'b0000;
    parameter FDA_RELATIVE = 4'b0000;
    parameter PLLOUT_SELECT = "GENCLK";
    parameter DIVR = 4'b0000;
    parameter DIVF = 7'b0000000;
    parameter DIVQ = 3'b000;
    parameter FILTER_RANGE = 3'b000;
    parameter ENABLE_ICEGATE = 1'b0;
    parameter TEST_MODE = 1'b0;
    parameter EXTERNAL_DIVIDE_FACTOR = 1;
    // verilator lint_on UNUSEDPARAM
    // model only: cycles from start-up (or RESETB) to LOCK
    parameter integer LOCK_CYCLES = 64;

    generate
        if (FEEDBACK_PATH != "SIMPLE" || PLLOUT_SELECT != "GENCLK") begin : g_bad_mode
            sb_pll40_pad_model_error_only_simple_genclk_modelled u_err();
        end
        if (LOCK_CYCLES < 1) begin : g_bad_lock
            sb_pll40_pad_model_error_lock_cycles_below_one u_err();
        end
    endgenerate

    // cycles left until LOCK
    localparam integer CW = $clog2(LOCK_CYCLES + 1);
    localparam [CW-1:0] LOCK_N = LOCK_CYCLES[CW-1:0];
    reg [CW-1:0] left_q = LOCK_N;

    always @(posedge PACKAGEPIN) begin
        if (!RESETB || BYPASS) left_q <= LOCK_N;
        else if (left_q != {CW{1'b0}}) left_q <= left_q - 1'b1;
    end

    assign PLLOUTCORE   = PACKAGEPIN;
    assign PLLOUTGLOBAL = PACKAGEPIN;
    assign LOCK         = (left_q == {CW{1'b0}});
    assign SDO          = 1'b0;
endmodule
`default_nettype wire
