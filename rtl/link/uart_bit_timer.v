`default_nettype none
// uart_bit_timer: the bit-period counter of the UARTs (uart_rx, uart_tx).
//
// cnt_o counts the clock cycles within the current bit, 0 .. CLKS_PER_BIT-1; tick_o is high
// in the last cycle of a bit (cnt_o == CLKS_PER_BIT-1). Each cycle, in priority order: rst
// (synchronous, active high) clears the count; load_i sets it to LOAD (uart_rx starts the
// start bit at CLKS_PER_BIT - (CLKS_PER_BIT-1)/2, so that it ticks in the middle of the bit;
// uart_tx at 0); else it advances, from the last cycle of a bit back to 0. It runs freely
// between characters: the UARTs look at tick_o only while a character is on the line.
//
// Drive: load_i at the start of a character; act on tick_o while it lasts.
module uart_bit_timer #(
    parameter integer CLKS_PER_BIT = 104,  // clock cycles per bit (>= 4)
    parameter integer LOAD         = 0     // the count load_i sets, 0 .. CLKS_PER_BIT-1
) (
    input  wire                            clk,
    input  wire                            rst,
    input  wire                            load_i,
    output wire                            tick_o,   // the last cycle of a bit
    output wire [$clog2(CLKS_PER_BIT)-1:0] cnt_o     // cycles within the bit
);
    localparam integer CW = $clog2(CLKS_PER_BIT);
    localparam [31:0]   CNT_LAST32 = CLKS_PER_BIT - 1;
    localparam [31:0]   LOAD32     = LOAD;
    localparam [CW-1:0] CNT_LAST   = CNT_LAST32[CW-1:0];

    generate
        if (CLKS_PER_BIT < 4) begin : g_bad_cpb
            rtunit_param_error_uart_clks_per_bit u_err ();
        end
        if (LOAD < 0 || LOAD >= CLKS_PER_BIT) begin : g_bad_load
            rtunit_param_error_uart_bit_timer_load u_err ();
        end
    endgenerate

    reg [CW-1:0] cnt_q;
    assign tick_o = (cnt_q == CNT_LAST);
    assign cnt_o  = cnt_q;

    always @(posedge clk) begin
        if (rst)         cnt_q <= {CW{1'b0}};
        else if (load_i) cnt_q <= LOAD32[CW-1:0];
        else             cnt_q <= tick_o ? {CW{1'b0}} : cnt_q + 1'b1;
    end
endmodule
`default_nettype wire
