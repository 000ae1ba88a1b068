`default_nettype none
// uart_tx: 8N1 UART transmitter with a valid/ready byte sink.
//
// A byte accepted in cycle t is sent as a start bit (low) from cycle t+1, then 8 data bits LSB
// first and a stop bit (high), each exactly CLKS_PER_BIT cycles. in_ready_o is high when idle
// and in the last cycle of a stop bit, so back-to-back bytes leave with no idle gap (10 bit
// times per byte). in_ready_o does not depend on in_valid_i. The line (tx_o) is driven
// straight from a flop and is high whenever no character is being sent.
module uart_tx #(
    parameter integer CLKS_PER_BIT = 104   // clock cycles per bit (>= 4)
) (
    input  wire       clk,
    input  wire       rst,          // synchronous, active high
    // byte sink
    input  wire       in_valid_i,
    output wire       in_ready_o,
    input  wire [7:0] in_data_i,
    // serial output
    output wire       tx_o,
    // status
    output wire       busy_o        // a character is on the line
);
    localparam integer CW = $clog2(CLKS_PER_BIT);

    reg [9:0]    sr_q;        // {stop, data[7:0], start}; sr_q[0] is the line; shifts in ones
    reg          busy_q;
    reg [3:0]    bit_idx_q;   // 0 = start, 1..8 = data, 9 = stop
    wire          tick;       // the last cycle of a bit
    // verilator lint_off UNUSEDSIGNAL
    wire [CW-1:0] cnt;        // cycles within the current bit (the formal properties read it)
    // verilator lint_on UNUSEDSIGNAL

    wire last = busy_q && (bit_idx_q == 4'd9) && tick;
    assign in_ready_o = !busy_q || last;
    wire fire = in_valid_i && in_ready_o;
    assign tx_o   = sr_q[0];
    assign busy_o = busy_q;

    // the bit period (uart_bit_timer): from 0 at the start bit
    uart_bit_timer #(.CLKS_PER_BIT(CLKS_PER_BIT), .LOAD(0)) u_timer (
        .clk(clk), .rst(rst), .load_i(fire), .tick_o(tick), .cnt_o(cnt)
    );

    always @(posedge clk) begin
        if (rst) begin
            sr_q      <= 10'h3FF;
            busy_q    <= 1'b0;
            bit_idx_q <= 4'd0;
        end else if (fire) begin
            sr_q      <= {1'b1, in_data_i, 1'b0};
            busy_q    <= 1'b1;
            bit_idx_q <= 4'd0;
        end else if (busy_q && tick) begin
            sr_q <= {1'b1, sr_q[9:1]};
            if (bit_idx_q == 4'd9)
                busy_q <= 1'b0;
            else
                bit_idx_q <= bit_idx_q + 1'b1;
        end
    end

`ifdef FORMAL
    // ---------------------------------------------------------------------------------------
    // Properties (formal/uart_tx.sby). A shadow timer f_t runs from the cycle after each
    // accepted byte; the line must show start, the 8 data bits LSB first and stop, each for
    // exactly CLKS_PER_BIT cycles, the sink must stay not-ready until the last stop cycle, and
    // the line must be high whenever no byte is in flight.
    // ---------------------------------------------------------------------------------------
    localparam integer FT = 10 * CLKS_PER_BIT;
    localparam integer TW = $clog2(FT + 1);
    `include "formal_past.vh"

    reg          f_act;
    reg [7:0]    f_byte;
    reg [TW-1:0] f_t;
    wire [3:0]   f_bit = f_t / CLKS_PER_BIT;
    wire [9:0]   f_frame = {1'b1, f_byte, 1'b0};
    wire [19:0]  f_sr_full = {10'h3FF, f_frame} >> f_bit;

    always @(posedge clk) begin
        if (rst) begin
            f_act <= 1'b0;
            f_t   <= 0;
        end else if (fire) begin
            f_act  <= 1'b1;
            f_byte <= in_data_i;
            f_t    <= 0;
        end else if (f_act) begin
            if (f_t == FT - 1)
                f_act <= 1'b0;
            else
                f_t <= f_t + 1'b1;
        end
    end

    always @* begin
        if (f_past_valid && !rst) begin
            if (!f_act) begin
                assert(tx_o);             // idle line is high
                assert(!busy_q);
                assert(in_ready_o);
            end else begin
                assert(f_t < FT);
                assert(busy_q);
                if (f_bit == 0)
                    assert(!tx_o);                     // start bit
                else if (f_bit <= 8)
                    assert(tx_o == f_byte[f_bit - 1]);  // data, LSB first
                else
                    assert(tx_o);                      // stop bit
                // not ready before the last stop-bit cycle
                assert(in_ready_o == (f_t == FT - 1));
                // internal state matches the shadow (induction strengthening)
                assert(bit_idx_q == f_bit);
                assert(cnt == f_t % CLKS_PER_BIT);
                assert(sr_q == f_sr_full[9:0]);
            end
        end
    end
`endif
endmodule
`default_nettype wire
