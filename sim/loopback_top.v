`default_nettype none
// loopback_top: TEST-ONLY stand-in for rtunit_top, with the same ports, used to test the
// simulator harness (sim/sim_main.cpp) and its TCP bridge without the ray-tracing core.
//
// It is a real 8N1 UART receiver and transmitter at CLKS_PER_BIT clocks per bit joined by a
// small byte FIFO: every byte received on uart_rx_i is sent back on uart_tx_o. With
// SCRAMBLE = 1 the echoed byte is XORed with the low 8 bits of the number of bytes received
// before it, so the echo is stateful (a test can see that device state survives a host
// reconnect) and is never a plain wire; SCRAMBLE = 0 is a plain echo (handy with a terminal).
//
// Driving it: hold rst high for at least one clock, keep uart_rx_i high (idle) otherwise
// except for 8N1 frames at CLKS_PER_BIT clocks per bit. idle_o is high when no byte is being
// received, none is queued and the transmitter is idle, i.e. further clocks change nothing.
// The UART logic is written inline (not rtl/link/uart_rx.v, rtl/link/uart_tx.v) so that the harness
// tests do not depend on the core's RTL.
module loopback_top #(
    // Clocks per UART bit; the harness must be run with the same value.
    parameter integer CLKS_PER_BIT = 4,
    // Accepted for parameter compatibility with rtunit_top (informational only here).
    parameter integer CLOCK_HZ = 12000000,
    parameter integer BAUD = 3000000,
    // 1: echo byte XOR (bytes received so far, mod 256); 0: plain echo.
    parameter integer SCRAMBLE = 1,
    // log2 of the echo FIFO depth (bytes).
    parameter integer FIFO_LOG2 = 4
) (
    // Clock and active-high synchronous reset.
    input  wire       clk,
    input  wire       rst,
    // UART pins (idle high).
    input  wire       uart_rx_i,
    output wire       uart_tx_o,
    // High when nothing is in progress.
    output wire       idle_o,
    // Status: {fifo overflow seen, framing error seen, rx busy, tx busy}.
    output wire [3:0] led_o
);
    // Elaboration-time parameter checks.
    generate
        if (CLKS_PER_BIT < 2) begin : g_bad_cpb
            rtunit_param_error_clks_per_bit u_err();
        end
        if (SCRAMBLE != 0 && SCRAMBLE != 1) begin : g_bad_scramble
            rtunit_param_error_scramble u_err();
        end
        if (FIFO_LOG2 < 1 || FIFO_LOG2 > 12) begin : g_bad_fifo
            rtunit_param_error_fifo_log2 u_err();
        end
        // CLOCK_HZ and BAUD only need to be positive; the harness sets the bit timing.
        if (CLOCK_HZ <= 0 || BAUD <= 0) begin : g_bad_rate
            rtunit_param_error_clock_or_baud u_err();
        end
    endgenerate

    localparam integer CW = 16;                  // bit-timing counter width
    localparam [CW-1:0] CPB = CLKS_PER_BIT[CW-1:0];
    localparam [CW-1:0] HALF = CPB >> 1;
    localparam integer DEPTH = 1 << FIFO_LOG2;

    // ---------------------------------------------------------------- receiver
    localparam [1:0] RX_IDLE = 2'd0, RX_START = 2'd1, RX_DATA = 2'd2, RX_STOP = 2'd3;
    reg        rx_meta, rx_sync;                 // two-flop synchronizer
    reg [1:0]  rx_state;
    reg [CW-1:0] rx_cnt;
    reg [2:0]  rx_bit;
    reg [7:0]  rx_shift;
    reg        rx_done;                          // one-cycle strobe: rx_shift holds a byte
    reg        framing_err;
    reg [7:0]  rx_count;                         // bytes received (mod 256)

    always @(posedge clk) begin
        if (rst) begin
            rx_meta <= 1'b1;
            rx_sync <= 1'b1;
            rx_state <= RX_IDLE;
            rx_cnt <= {CW{1'b0}};
            rx_bit <= 3'd0;
            rx_shift <= 8'd0;
            rx_done <= 1'b0;
            framing_err <= 1'b0;
        end else begin
            rx_meta <= uart_rx_i;
            rx_sync <= rx_meta;
            rx_done <= 1'b0;
            case (rx_state)
                RX_IDLE: begin
                    if (!rx_sync) begin
                        rx_state <= RX_START;
                        rx_cnt <= {{(CW-1){1'b0}}, 1'b1};
                    end
                end
                RX_START: begin
                    if (rx_cnt == HALF) begin
                        // Middle of the start bit: still low means a real start bit.
                        rx_state <= rx_sync ? RX_IDLE : RX_DATA;
                        rx_cnt <= {{(CW-1){1'b0}}, 1'b1};
                        rx_bit <= 3'd0;
                    end else begin
                        rx_cnt <= rx_cnt + 1'b1;
                    end
                end
                RX_DATA: begin
                    if (rx_cnt == CPB) begin
                        rx_shift <= {rx_sync, rx_shift[7:1]};
                        rx_cnt <= {{(CW-1){1'b0}}, 1'b1};
                        if (rx_bit == 3'd7) rx_state <= RX_STOP;
                        rx_bit <= rx_bit + 1'b1;
                    end else begin
                        rx_cnt <= rx_cnt + 1'b1;
                    end
                end
                default: begin // RX_STOP
                    if (rx_cnt == CPB) begin
                        rx_state <= RX_IDLE;
                        if (rx_sync) rx_done <= 1'b1;
                        else framing_err <= 1'b1;
                    end else begin
                        rx_cnt <= rx_cnt + 1'b1;
                    end
                end
            endcase
        end
    end

    // ---------------------------------------------------------------- echo FIFO
    reg [7:0]         fifo_mem [0:DEPTH-1];
    reg [FIFO_LOG2:0] wr_ptr, rd_ptr;            // one extra bit tells full from empty
    reg               overflow;
    wire              fifo_empty = (wr_ptr == rd_ptr);
    wire              fifo_full = (wr_ptr[FIFO_LOG2-1:0] == rd_ptr[FIFO_LOG2-1:0]) &&
                                  (wr_ptr[FIFO_LOG2] != rd_ptr[FIFO_LOG2]);
    wire [7:0]        echo_byte = (SCRAMBLE != 0) ? (rx_shift ^ rx_count) : rx_shift;
    wire              tx_start;

    always @(posedge clk) begin
        if (rx_done && !fifo_full) fifo_mem[wr_ptr[FIFO_LOG2-1:0]] <= echo_byte;
    end

    always @(posedge clk) begin
        if (rst) begin
            wr_ptr <= {(FIFO_LOG2+1){1'b0}};
            rd_ptr <= {(FIFO_LOG2+1){1'b0}};
            overflow <= 1'b0;
            rx_count <= 8'd0;
        end else begin
            if (rx_done) begin
                rx_count <= rx_count + 1'b1;
                if (fifo_full) overflow <= 1'b1;
                else wr_ptr <= wr_ptr + 1'b1;
            end
            if (tx_start) rd_ptr <= rd_ptr + 1'b1;
        end
    end

    // ---------------------------------------------------------------- transmitter
    reg          tx_busy;
    reg [9:0]    tx_shift;                       // {stop, data[7:0], start}, LSB first
    reg [3:0]    tx_bit;
    reg [CW-1:0] tx_cnt;
    reg          tx_line;
    // The last cycle of a stop bit: the next byte may start right after it (exactly 10 bits
    // per byte, so the echo keeps up with a back-to-back sender).
    wire         tx_last = tx_busy && (tx_cnt == CPB) && (tx_bit == 4'd9);
    assign tx_start = (!tx_busy || tx_last) && !fifo_empty;

    always @(posedge clk) begin
        if (rst) begin
            tx_busy <= 1'b0;
            tx_shift <= 10'h3FF;
            tx_bit <= 4'd0;
            tx_cnt <= {CW{1'b0}};
            tx_line <= 1'b1;
        end else if (tx_start) begin
            tx_busy <= 1'b1;
            tx_shift <= {1'b1, fifo_mem[rd_ptr[FIFO_LOG2-1:0]], 1'b0};
            tx_line <= 1'b0;                     // start bit goes out now
            tx_bit <= 4'd0;
            tx_cnt <= {{(CW-1){1'b0}}, 1'b1};
        end else if (tx_busy) begin
            if (tx_cnt == CPB) begin
                tx_cnt <= {{(CW-1){1'b0}}, 1'b1};
                if (tx_bit == 4'd9) begin
                    tx_busy <= 1'b0;             // stop bit finished
                    tx_line <= 1'b1;
                end else begin
                    tx_bit <= tx_bit + 1'b1;
                    tx_line <= tx_shift[tx_bit + 1'b1];
                end
            end else begin
                tx_cnt <= tx_cnt + 1'b1;
            end
        end
    end

    assign uart_tx_o = tx_line;
    assign idle_o = (rx_state == RX_IDLE) && rx_sync && rx_meta && uart_rx_i && fifo_empty &&
                    !tx_busy;
    assign led_o = {overflow, framing_err, rx_state != RX_IDLE, tx_busy};
endmodule
`default_nettype wire
