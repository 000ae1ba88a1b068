`default_nettype none
// uart_rx: 8N1 UART receiver.
//
// The pin passes a 2-flop synchronizer. A low level seen in idle starts a character; the
// start bit is re-sampled at its middle (a high level there is a false start: ignored) and
// each data bit (LSB first) and the stop bit are sampled one bit time apart from there. The
// receiver is back in idle right after the stop-bit sample (mid stop bit), so a sender that is
// a few percent fast is still followed. At large CLKS_PER_BIT the sample point is centred, which
// tolerates well over +-2% baud mismatch; CLKS_PER_BIT = 4 works with a matched clock.
//
// Outputs: a UART cannot be backpressured, so a received byte is a one-cycle strobe:
// data_valid_o is high for exactly one cycle with data_o valid in that cycle (data_o holds
// until the next character's data bits arrive). The consumer must take it in that cycle (the
// front end writes it into a FIFO unconditionally). A stop bit sampled low drops the byte and
// pulses frame_err_o for one cycle instead; the receiver then waits for the line to return
// high before looking for the next start bit.
module uart_rx #(
    parameter integer CLKS_PER_BIT = 104   // clock cycles per bit (>= 4)
) (
    input  wire       clk,
    input  wire       rst,            // synchronous, active high
    input  wire       rx_i,           // serial input pin (asynchronous)
    // received characters
    output wire       data_valid_o,   // one-cycle strobe: data_o holds a received byte
    output wire [7:0] data_o,
    output wire       frame_err_o,    // one-cycle strobe: a character had a low stop bit
    // status
    output wire       busy_o          // a character is being received (or just delivered)
);
    // sample offset inside a bit, counted from the first cycle the synchronized line is low:
    // the start bit's count starts at CNT_START and reaches its last cycle OFF cycles later
    localparam integer OFF       = (CLKS_PER_BIT - 1) / 2;
    localparam integer CNT_START = CLKS_PER_BIT - OFF;

    localparam [2:0] S_IDLE  = 3'd0,  // waiting for a start bit
                     S_START = 3'd1,  // timing to the middle of the start bit
                     S_DATA  = 3'd2,  // sampling 8 data bits
                     S_STOP  = 3'd3,  // sampling the stop bit
                     S_WAIT  = 3'd4;  // after a framing error: wait for the line to go high

    reg          rx_meta_q, rx_s_q; // synchronizer
    reg [2:0]    state_q;
    reg [2:0]    bit_idx_q;
    reg [7:0]    sr_q;              // data shift register, LSB first
    reg          data_valid_q, frame_err_q;

    assign data_o       = sr_q;
    assign data_valid_o = data_valid_q;
    assign frame_err_o  = frame_err_q;
    assign busy_o       = (state_q != S_IDLE) || data_valid_q;

    // cycles within the current bit (uart_bit_timer): from CNT_START at a start bit; tick is
    // the sample point (the bit's last count)
    wire tick;
    // verilator lint_off PINCONNECTEMPTY
    uart_bit_timer #(.CLKS_PER_BIT(CLKS_PER_BIT), .LOAD(CNT_START)) u_timer (
        .clk(clk), .rst(rst), .load_i(state_q == S_IDLE && !rx_s_q), .tick_o(tick), .cnt_o()
    );
    // verilator lint_on PINCONNECTEMPTY

    always @(posedge clk) begin
        if (rst) begin
            rx_meta_q    <= 1'b1;
            rx_s_q       <= 1'b1;
            state_q      <= S_IDLE;
            bit_idx_q    <= 3'd0;
            sr_q         <= 8'h00;
            data_valid_q <= 1'b0;
            frame_err_q  <= 1'b0;
        end else begin
            rx_meta_q    <= rx_i;
            rx_s_q       <= rx_meta_q;
            data_valid_q <= 1'b0;
            frame_err_q  <= 1'b0;
            case (state_q)
                S_IDLE: begin
                    if (!rx_s_q)
                        state_q <= S_START;     // the timer loads CNT_START
                end
                S_START: begin
                    if (tick) begin
                        if (rx_s_q) begin
                            state_q <= S_IDLE;  // false start (glitch)
                        end else begin
                            state_q   <= S_DATA;
                            bit_idx_q <= 3'd0;
                        end
                    end
                end
                S_DATA: begin
                    if (tick) begin
                        sr_q      <= {rx_s_q, sr_q[7:1]};
                        bit_idx_q <= bit_idx_q + 1'b1;
                        if (bit_idx_q == 3'd7)
                            state_q <= S_STOP;
                    end
                end
                S_STOP: begin
                    if (tick) begin
                        if (rx_s_q) begin
                            data_valid_q <= 1'b1;
                            state_q      <= S_IDLE;
                        end else begin
                            frame_err_q <= 1'b1;
                            state_q     <= S_WAIT;
                        end
                    end
                end
                S_WAIT: begin
                    if (rx_s_q)
                        state_q <= S_IDLE;
                end
                default: state_q <= S_IDLE;
            endcase
        end
    end
endmodule
`default_nettype wire
