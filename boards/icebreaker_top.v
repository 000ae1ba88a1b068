`default_nettype none
// icebreaker_top: rtunit on the iCEBreaker (iCE40 UP5K-SG48): clock, reset and pins only.
//
// The 12 MHz oscillator (pin 35) clocks the design directly (PLL = 0) or through the PLL
// (PLL = 1: SB_PLL40_PAD, clock = 12 MHz * (PLL_DIVF+1) / ((PLL_DIVR+1) * 2^PLL_DIVQ), which
// must equal CLOCK_HZ - checked below). reset_sync holds the core in reset after
// configuration, while the PLL is unlocked and while the user button (BTN_N, active low) is
// pressed. The FTDI's second channel is the UART (RX pin 6, TX pin 9; /dev/ttyUSB1 on Linux).
// LEDs (active low): red = received-byte overflow, green = core busy.
//
// All rtunit_top parameters pass straight through; the build (make bitstream
// BOARD=icebreaker) sets them from rtunit.config.BOARDS["icebreaker"].
module icebreaker_top #(
    // clocking
    parameter integer CLOCK_HZ     = 12000000,   // core clock (Hz)
    parameter integer BAUD         = 3000000,    // UART rate
    parameter integer CLKS_PER_BIT = 4,          // CLOCK_HZ / BAUD
    parameter integer PLL          = 0,          // 0: 12 MHz oscillator, 1: SB_PLL40_PAD
    parameter integer PLL_DIVR     = 0,          // PLL reference divider - 1 (0..15)
    parameter integer PLL_DIVF     = 0,          // PLL feedback divider - 1 (0..127)
    parameter integer PLL_DIVQ     = 0,          // PLL output divider, log2 (1..6)
    parameter integer PLL_FILTER   = 1,          // PLL loop filter range (icepll)
    // arithmetic and capacity (rtunit_top)
    parameter integer EXP_W        = 6,          // fp20 (rtunit.config.BOARDS["icebreaker"])
    parameter integer MAN_W        = 13,
    parameter integer INTERSECTOR  = 0,          // rtunit_top INTERSECTOR
    parameter integer QBOX         = 0,          // rtunit_top QBOX (quantized boxes, fp32)
    parameter [127:0] NAME         = "fp20-mt",
    parameter integer NODE_CAP     = 1170,       // 16384 words / 14: one SPRAM pair
    parameter integer TRI_CAP      = 1260,       // 16384 words / 13: one SPRAM pair
    parameter integer RAY_QUEUE    = 8,
    parameter integer RAY_FIFO     = 0,          // rtunit_top RAY_FIFO (0: no ray queue, saves EBR)
    parameter integer TRI_RF       = 1,          // rtunit_top TRI_RF (1: register file in EBR)
    parameter integer HIT_QUEUE    = 8,
    parameter integer STACK_DEPTH  = 32,
    parameter integer MEMCRC       = 0           // rtunit_top MEMCRC (0: saves ~130 LCs)
) (
    input  wire CLK,        // 12 MHz oscillator, pin 35
    input  wire RX,         // UART from the host, pin 6
    output wire TX,         // UART to the host, pin 9
    input  wire BTN_N,      // user button, active low, pin 10
    output wire LEDR_N,     // red LED, active low, pin 11
    output wire LEDG_N      // green LED, active low, pin 37
);
    localparam integer OSC_HZ = 12000000;

    generate
        if (PLL == 0 && CLOCK_HZ != OSC_HZ) begin : g_bad_clock
            rtunit_param_error_icebreaker_clock_needs_pll u_err();
        end
        if (PLL != 0 && OSC_HZ / (PLL_DIVR + 1) * (PLL_DIVF + 1) / (1 << PLL_DIVQ) != CLOCK_HZ)
        begin : g_bad_pll
            rtunit_param_error_icebreaker_pll_does_not_give_clock_hz u_err();
        end
        if (CLKS_PER_BIT * BAUD > CLOCK_HZ + CLOCK_HZ / 50 ||
            CLKS_PER_BIT * BAUD < CLOCK_HZ - CLOCK_HZ / 50) begin : g_bad_baud
            rtunit_param_error_icebreaker_baud_error_over_2_percent u_err();
        end
    endgenerate

    // ------------------------------------------------------------------ clock
    wire clk, pll_locked;
    generate
        if (PLL != 0) begin : g_pll
            // verilator lint_off UNUSEDSIGNAL
            wire pll_core, pll_sdo;         // unused PLL outputs
            // verilator lint_on UNUSEDSIGNAL
            SB_PLL40_PAD #(
                .FEEDBACK_PATH("SIMPLE"),
                .DIVR(PLL_DIVR), .DIVF(PLL_DIVF), .DIVQ(PLL_DIVQ), .FILTER_RANGE(PLL_FILTER)
            ) u_pll (
                .PACKAGEPIN(CLK), .PLLOUTGLOBAL(clk), .PLLOUTCORE(pll_core), .LOCK(pll_locked),
                .RESETB(1'b1), .BYPASS(1'b0), .EXTFEEDBACK(1'b0), .DYNAMICDELAY(8'd0),
                .LATCHINPUTVALUE(1'b0), .SDI(1'b0), .SCLK(1'b0), .SDO(pll_sdo)
            );
        end else begin : g_osc
            assign clk = CLK;
            assign pll_locked = 1'b1;
        end
    endgenerate

    // ------------------------------------------------------------------ reset
    wire rst;
    reset_sync #(.HOLD_W(8)) u_reset (
        .clk(clk), .rst_req_i(!BTN_N || !pll_locked), .rst_o(rst)
    );

    // ------------------------------------------------------------------ the device
    // verilator lint_off UNUSEDSIGNAL
    wire [3:0] led;                 // heartbeat and link-active are not shown
    wire       idle;
    // verilator lint_on UNUSEDSIGNAL
    rtunit_top #(
        .CLKS_PER_BIT(CLKS_PER_BIT), .CLOCK_HZ(CLOCK_HZ), .BAUD(BAUD),
        .EXP_W(EXP_W), .MAN_W(MAN_W), .INTERSECTOR(INTERSECTOR), .NAME(NAME),
        .NODE_CAP(NODE_CAP), .TRI_CAP(TRI_CAP), .RAY_QUEUE(RAY_QUEUE), .RAY_FIFO(RAY_FIFO),
        .TRI_RF(TRI_RF), .QBOX(QBOX), .HIT_QUEUE(HIT_QUEUE),
        .STACK_DEPTH(STACK_DEPTH), .MEM_STYLE(1), .MEMCRC(MEMCRC)
    ) u_rtunit (
        .clk(clk), .rst(rst),
        .uart_rx_i(RX), .uart_tx_o(TX),
        .idle_o(idle), .led_o(led)
    );

    assign LEDR_N = !led[2];
    assign LEDG_N = !led[0];
endmodule
`default_nettype wire
