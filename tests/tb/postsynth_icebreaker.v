`default_nettype none
// postsynth_icebreaker: the post-synthesis netlist of icebreaker_top behind the simulator
// harness's port list (that of rtunit_top), for tests/system/test_postsynth.py.
//
// rst drives the user button (BTN_N = !rst), so the board top's own reset synchronizer runs
// as on the board. idle_o is tied low: the netlist does not expose the core's idle signal, so
// the harness clocks continuously. led_o = {0, 0, red, green} (LEDs are active low on the pins).
module postsynth_icebreaker #(
    // the harness's UART bit time; the netlist has its own baked in (config.BOARDS), which
    // the test passes here - build_sim always sets it
    // verilator lint_off UNUSEDPARAM
    parameter integer CLKS_PER_BIT = 4
    // verilator lint_on UNUSEDPARAM
) (
    input  wire       clk,
    input  wire       rst,
    input  wire       uart_rx_i,
    output wire       uart_tx_o,
    output wire       idle_o,
    output wire [3:0] led_o
);
    wire ledr_n, ledg_n;
    icebreaker_top u_board (
        .CLK(clk), .RX(uart_rx_i), .TX(uart_tx_o), .BTN_N(!rst),
        .LEDR_N(ledr_n), .LEDG_N(ledg_n)
    );
    assign idle_o = 1'b0;
    assign led_o  = {2'b00, !ledr_n, !ledg_n};
endmodule
`default_nettype wire
