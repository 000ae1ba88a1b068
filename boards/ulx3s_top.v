`default_nettype none
// ulx3s_top: rtunit on the ULX3S (ECP5 LFE5U-12F/25F/45F/85F, CABGA381): clock, reset, pins.
//
// The 25 MHz oscillator (G2) feeds an EHXPLLL: clock = 25 MHz * PLL_FB_DIV / PLL_IN_DIV (VCO =
// clock * PLL_OUT_DIV, 400..800 MHz; checked below against CLOCK_HZ). reset_sync holds the
// core in reset after configuration, while the PLL is unlocked and while FIRE1 (R1, active
// high) is pressed. The FT231X is the UART (FPGA TX on L4 = ftdi_rxd, RX on M1 = ftdi_txd;
// /dev/ttyUSB0 on Linux). LEDs 0..3 show {core busy, link active, rx overflow, heartbeat},
// LED 7 shows PLL lock.
//
// All rtunit_top parameters pass straight through; the build (make bitstream
// BOARD=ulx3s-85f etc.) sets them from rtunit.config.BOARDS.
module ulx3s_top #(
    // clocking
    parameter integer CLOCK_HZ     = 30000000,   // core clock (Hz)
    parameter integer BAUD         = 3000000,    // UART rate
    parameter integer CLKS_PER_BIT = 10,         // CLOCK_HZ / BAUD
    parameter integer PLL_IN_DIV   = 5,          // EHXPLLL CLKI_DIV
    parameter integer PLL_FB_DIV   = 6,          // EHXPLLL CLKFB_DIV
    parameter integer PLL_OUT_DIV  = 20,         // EHXPLLL CLKOP_DIV
    // arithmetic and capacity (rtunit_top)
    parameter integer EXP_W        = 8,
    parameter integer MAN_W        = 23,
    parameter integer INTERSECTOR  = 0,          // rtunit_top INTERSECTOR
    parameter integer QBOX         = 0,          // rtunit_top QBOX (quantized boxes, fp32)
    parameter [127:0] NAME         = "fp32-mt",
    parameter integer NODE_CAP     = 1024,
    parameter integer TRI_CAP      = 1024,
    parameter integer RAY_QUEUE    = 32,
    parameter integer RAY_FIFO     = 1,          // rtunit_top RAY_FIFO (ray queue in EBR)
    parameter integer TRI_RF       = 0,          // rtunit_top TRI_RF (flip-flops)
    parameter integer HIT_QUEUE    = 32,
    parameter integer STACK_DEPTH  = 32,
    parameter integer CORE         = 0,          // rtunit_top CORE (1: rt_core_mt)
    parameter integer N_CTX        = 32          // rtunit_top N_CTX (rt_core_mt contexts)
) (
    input  wire       clk_25mhz,   // 25 MHz oscillator, G2
    input  wire       ftdi_txd,    // UART from the host (FT231X TXD), M1
    output wire       ftdi_rxd,    // UART to the host (FT231X RXD), L4
    input  wire [1:1] btn,         // FIRE1, active high, R1
    output wire [7:0] led          // B2 C2 C1 D2 D1 E2 E1 H3
);
    localparam integer OSC_HZ = 25000000;

    generate
        if (OSC_HZ / PLL_IN_DIV * PLL_FB_DIV != CLOCK_HZ || OSC_HZ % PLL_IN_DIV != 0)
        begin : g_bad_pll
            rtunit_param_error_ulx3s_pll_does_not_give_clock_hz u_err();
        end
        if (CLOCK_HZ / 1000000 * PLL_OUT_DIV < 400 || CLOCK_HZ / 1000000 * PLL_OUT_DIV > 800)
        begin : g_bad_vco
            rtunit_param_error_ulx3s_pll_vco_out_of_range u_err();
        end
        if (CLKS_PER_BIT * BAUD > CLOCK_HZ + CLOCK_HZ / 50 ||
            CLKS_PER_BIT * BAUD < CLOCK_HZ - CLOCK_HZ / 50) begin : g_bad_baud
            rtunit_param_error_ulx3s_baud_error_over_2_percent u_err();
        end
    endgenerate

    // ------------------------------------------------------------------ clock
    wire clk, pll_locked;
    (* FREQUENCY_PIN_CLKI = "25", ICP_CURRENT = "12", LPF_RESISTOR = "8", MFG_ENABLE_FILTEROPAMP = "1", MFG_GMCREF_SEL = "2" *)
    EHXPLLL #(
        .PLLRST_ENA("DISABLED"), .INTFB_WAKE("DISABLED"), .STDBY_ENABLE("DISABLED"),
        .DPHASE_SOURCE("DISABLED"), .OUTDIVIDER_MUXA("DIVA"), .OUTDIVIDER_MUXB("DIVB"),
        .OUTDIVIDER_MUXC("DIVC"), .OUTDIVIDER_MUXD("DIVD"),
        .CLKI_DIV(PLL_IN_DIV), .CLKFB_DIV(PLL_FB_DIV),
        .CLKOP_ENABLE("ENABLED"), .CLKOP_DIV(PLL_OUT_DIV), .CLKOP_CPHASE(PLL_OUT_DIV - 1),
        .CLKOP_FPHASE(0), .FEEDBK_PATH("CLKOP")
    ) u_pll (
        .CLKI(clk_25mhz), .CLKFB(clk), .CLKOP(clk), .LOCK(pll_locked),
        .RST(1'b0), .STDBY(1'b0), .PHASESEL0(1'b0), .PHASESEL1(1'b0), .PHASEDIR(1'b1),
        .PHASESTEP(1'b1), .PHASELOADREG(1'b1), .PLLWAKESYNC(1'b0), .ENCLKOP(1'b0)
    );

    // ------------------------------------------------------------------ reset
    wire rst;
    reset_sync #(.HOLD_W(8)) u_reset (
        .clk(clk), .rst_req_i(btn[1] || !pll_locked), .rst_o(rst)
    );

    // ------------------------------------------------------------------ the device
    wire [3:0] status;
    // verilator lint_off UNUSEDSIGNAL
    wire       idle;
    // verilator lint_on UNUSEDSIGNAL
    rtunit_top #(
        .CLKS_PER_BIT(CLKS_PER_BIT), .CLOCK_HZ(CLOCK_HZ), .BAUD(BAUD),
        .EXP_W(EXP_W), .MAN_W(MAN_W), .INTERSECTOR(INTERSECTOR), .NAME(NAME),
        .NODE_CAP(NODE_CAP), .TRI_CAP(TRI_CAP), .RAY_QUEUE(RAY_QUEUE), .RAY_FIFO(RAY_FIFO),
        .TRI_RF(TRI_RF), .QBOX(QBOX), .HIT_QUEUE(HIT_QUEUE),
        .STACK_DEPTH(STACK_DEPTH), .MEM_STYLE(0), .CORE(CORE), .N_CTX(N_CTX)
    ) u_rtunit (
        .clk(clk), .rst(rst),
        .uart_rx_i(ftdi_txd), .uart_tx_o(ftdi_rxd),
        .idle_o(idle), .led_o(status)
    );

    assign led = {pll_locked, 3'b000, status};
endmodule
`default_nettype wire
