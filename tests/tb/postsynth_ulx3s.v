`default_nettype none
// postsynth_ulx3s: the post-synthesis netlist of ulx3s_top behind the simulator harness's
// port list (that of rtunit_top), for tests/test_postsynth.py.
//
// clk drives the 25 MHz oscillator pin; the EHXPLLL model (tests/tb/ecp5/EHXPLLL.v) passes it
// through, so it is the core clock, and its LOCK holds the core in reset for its first
// cycles, as the PLL does on the board. rst drives FIRE1 (btn[1], active high), so the board
// top's own reset synchronizer runs. idle_o is tied low: the netlist does not expose the
// core's idle signal, so the harness clocks continuously. led_o = LEDs 3..0 {busy, link,
// rx overflow, heartbeat}.
module postsynth_ulx3s #(
    // the harness's UART bit time; the netlist has its own baked in (config.BOARDS), which
    // the test passes here - build_sim always sets it
    // verilator lint_off UNUSEDPARAM
    parameter integer CLKS_PER_BIT = 10
    // verilator lint_on UNUSEDPARAM
) (
    input  wire       clk,
    input  wire       rst,
    input  wire       uart_rx_i,
    output wire       uart_tx_o,
    output wire       idle_o,
    output wire [3:0] led_o
);
    wire [7:0] led;
    ulx3s_top u_board (
        .clk_25mhz(clk), .ftdi_txd(uart_rx_i), .ftdi_rxd(uart_tx_o), .btn(rst), .led(led)
    );
    assign idle_o = 1'b0;
    assign led_o  = led[3:0];
endmodule
`default_nettype wire
