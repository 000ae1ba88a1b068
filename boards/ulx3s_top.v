`default_nettype none
`include "sdram_timing.vh"
// ulx3s_top: rtunit on the ULX3S (ECP5 LFE5U-12F/25F/45F/85F, CABGA381): clock, reset, pins.
//
// The 25 MHz oscillator (G2) feeds an EHXPLLL: clock = 25 MHz * PLL_FB_DIV / PLL_IN_DIV (VCO =
// clock * PLL_OUT_DIV, 400..800 MHz; checked below against CLOCK_HZ). reset_sync holds the
// core in reset after configuration, while the PLL is unlocked and while FIRE1 (R1, active
// high) is pressed. The FT231X is the UART (FPGA TX on L4 = ftdi_rxd, RX on M1 = ftdi_txd;
// /dev/ttyUSB0 on Linux). LEDs 0..3 show {core busy, link active, rx overflow, heartbeat},
// LED 7 shows PLL lock.
//
// MEM_STYLE 2 puts the scene in the 32 MB SDRAM (rtunit_top -> rt_scene_sdram -> sdram_ctrl;
// pins: constraints/ulx3s.lpf). The SDRAM clock is a second PLL output (CLKOS) at the core
// clock, SDRAM_PHASE degrees behind it (180 by default): the controller's command and write
// registers change on the core clock's rising edge and the SDRAM samples them half a period
// later (setup and hold T/2 minus the output delays, ~15 ns each at 30 MHz); read data the
// SDRAM launches tAC (6 ns at CL2) after its edge is sampled at the next core edge, as the
// controller expects with RD_DELAY 0 (data CAS + 1 clocks after the READ leaves). DQ is a
// tristate buffer on the controller's sdram_dq_o / _oe_o / _i. Other styles leave the SDRAM
// pins idle (clock running, CKE low).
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
    parameter integer N_CTX        = 32,         // rtunit_top N_CTX (rt_core_mt contexts)
    parameter integer BOX_FOLD     = 1,          // rtunit_top BOX_FOLD, TRI_FOLD (rt_core_mt
    parameter integer TRI_FOLD     = 1,          //   units on fewer operators)
    parameter integer ADD_STAGES   = 2,          // rtunit_top ADD_STAGES (fp_add latency)
    parameter integer MUL_STAGES   = 2,          // rtunit_top MUL_STAGES (fp_mul latency)
    // scene memory (rtunit_top MEM_STYLE, SD_*)
    parameter integer MEM_STYLE    = 0,
    parameter integer SD_NODE_LINES = 512,
    parameter integer SD_TRI_LINES  = 512,
    parameter integer SD_NODE_PIN   = 256,
    parameter integer SD_TRI_PIN    = 0,
    parameter integer SD_NODE_WORDS = 0,         // rtunit_top SD_NODE_WORDS, VTX_CAP,
    parameter integer VTX_CAP       = 0,         //   SD_VTX_LINES (indexed triangles)
    parameter integer SD_VTX_LINES  = 512,
    parameter integer SDRAM_PHASE   = 180,       // SDRAM clock lag, degrees (multiple of
                                                 // 360 / PLL_OUT_DIV)
    // the frame unit (rtunit_top FRAME_UNIT, FRAME_PATHS)
    parameter integer FRAME_UNIT    = 0,
    parameter integer FRAME_PATHS   = 4
) (
    input  wire       clk_25mhz,   // 25 MHz oscillator, G2
    input  wire       ftdi_txd,    // UART from the host (FT231X TXD), M1
    output wire       ftdi_rxd,    // UART to the host (FT231X RXD), L4
    input  wire [1:1] btn,         // FIRE1, active high, R1
    output wire [7:0] led,         // B2 C2 C1 D2 D1 E2 E1 H3
    // SDRAM
    output wire        sdram_clk,
    output wire        sdram_cke,
    output wire        sdram_csn,
    output wire        sdram_rasn,
    output wire        sdram_casn,
    output wire        sdram_wen,
    output wire [1:0]  sdram_ba,
    output wire [12:0] sdram_a,
    output wire [1:0]  sdram_dqm,
    inout  wire [15:0] sdram_d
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
        if (SDRAM_PHASE < 0 || SDRAM_PHASE >= 360 || (SDRAM_PHASE * PLL_OUT_DIV) % 360 != 0)
        begin : g_bad_phase
            rtunit_param_error_ulx3s_sdram_phase_not_a_pll_step u_err();
        end
    endgenerate
    localparam integer SD_CPHASE = PLL_OUT_DIV - 1 + SDRAM_PHASE * PLL_OUT_DIV / 360;

    // ------------------------------------------------------------------ clock
    wire clk, pll_locked, clk_sdram;
    (* FREQUENCY_PIN_CLKI = "25", ICP_CURRENT = "12", LPF_RESISTOR = "8", MFG_ENABLE_FILTEROPAMP = "1", MFG_GMCREF_SEL = "2" *)
    EHXPLLL #(
        .PLLRST_ENA("DISABLED"), .INTFB_WAKE("DISABLED"), .STDBY_ENABLE("DISABLED"),
        .DPHASE_SOURCE("DISABLED"), .OUTDIVIDER_MUXA("DIVA"), .OUTDIVIDER_MUXB("DIVB"),
        .OUTDIVIDER_MUXC("DIVC"), .OUTDIVIDER_MUXD("DIVD"),
        .CLKI_DIV(PLL_IN_DIV), .CLKFB_DIV(PLL_FB_DIV),
        .CLKOP_ENABLE("ENABLED"), .CLKOP_DIV(PLL_OUT_DIV), .CLKOP_CPHASE(PLL_OUT_DIV - 1),
        .CLKOP_FPHASE(0), .FEEDBK_PATH("CLKOP"),
        .CLKOS_ENABLE("ENABLED"), .CLKOS_DIV(PLL_OUT_DIV), .CLKOS_CPHASE(SD_CPHASE),
        .CLKOS_FPHASE(0)
    ) u_pll (
        .CLKI(clk_25mhz), .CLKFB(clk), .CLKOP(clk), .CLKOS(clk_sdram), .LOCK(pll_locked),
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
    wire [15:0] sd_dq_o;
    wire [`SDRAM_CMD_W-1:0] sd_cmd;  // {dqm, a, ba, csn, rasn, casn, wen, cke}
    wire        sd_dq_oe;
    // verilator lint_off UNUSEDSIGNAL
    wire       idle;
    // verilator lint_on UNUSEDSIGNAL
    rtunit_top #(
        .CLKS_PER_BIT(CLKS_PER_BIT), .CLOCK_HZ(CLOCK_HZ), .BAUD(BAUD),
        .EXP_W(EXP_W), .MAN_W(MAN_W), .INTERSECTOR(INTERSECTOR), .NAME(NAME),
        .NODE_CAP(NODE_CAP), .TRI_CAP(TRI_CAP), .RAY_QUEUE(RAY_QUEUE), .RAY_FIFO(RAY_FIFO),
        .TRI_RF(TRI_RF), .QBOX(QBOX), .HIT_QUEUE(HIT_QUEUE),
        .STACK_DEPTH(STACK_DEPTH), .MEM_STYLE(MEM_STYLE), .CORE(CORE), .N_CTX(N_CTX),
        .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
        .BOX_FOLD(BOX_FOLD), .TRI_FOLD(TRI_FOLD),
        .SD_NODE_LINES(SD_NODE_LINES), .SD_TRI_LINES(SD_TRI_LINES),
        .SD_NODE_PIN(SD_NODE_PIN), .SD_TRI_PIN(SD_TRI_PIN),
        .SD_NODE_WORDS(SD_NODE_WORDS), .VTX_CAP(VTX_CAP), .SD_VTX_LINES(SD_VTX_LINES),
        .FRAME_UNIT(FRAME_UNIT), .FRAME_PATHS(FRAME_PATHS)
    ) u_rtunit (
        .clk(clk), .rst(rst),
        .uart_rx_i(ftdi_txd), .uart_tx_o(ftdi_rxd),
        .idle_o(idle), .led_o(status),
        .sdram_cmd_o(sd_cmd), .sdram_dq_o(sd_dq_o),
        .sdram_dq_oe_o(sd_dq_oe), .sdram_dq_i(sdram_d)
    );
    // the command bus (rtl/mem/sdram_timing.vh) onto the pins
    assign {sdram_dqm, sdram_a, sdram_ba, sdram_csn, sdram_rasn, sdram_casn, sdram_wen,
            sdram_cke} = sd_cmd;
    assign sdram_d   = sd_dq_oe ? sd_dq_o : 16'bz;
    assign sdram_clk = clk_sdram;

    assign led = {pll_locked, 3'b000, status};
endmodule
`default_nettype wire
