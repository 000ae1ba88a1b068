// Testbench for uart_tx and uart_rx (CLKS_PER_BIT parameter).
//
// +mode=0 (loopback): bytes from +in (one hex byte per line) are offered to uart_tx with random
//   idle cycles (+idle percent, +seed); uart_rx listens to uart_tx's line.
// +mode=1 (line): +in holds a line waveform, one hex word per line: bit 31 = level, bits 30..0
//   = how many cycles to hold it; uart_rx listens to that waveform (uart_tx stays idle).
// Events go to +out, one per line, cycle numbers in decimal:
//   acc C BB   uart_tx accepted byte BB in cycle C
//   tx C L     uart_tx's line changed to L in cycle C (initial level logged at cycle 0)
//   rx C BB    uart_rx delivered byte BB in cycle C
//   ferr C     uart_rx reported a framing error in cycle C
//   end C      last cycle
// Finishes when the input is used up and both sides have been quiet for 30 bit times.
`timescale 1ns/1ps
module tb_uart;
    parameter integer CLKS_PER_BIT = 16;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [31:0] items [0:(1<<18)-1];
    integer n_items, seed, idle_pct, mode, fout, pos, cyc, quiet, hold;
    reg [8*256-1:0] in_file, out_file;

    reg        tx_valid;
    wire       tx_ready;
    reg  [7:0] tx_data;
    wire       tx_line, tx_busy;
    reg        line;
    wire       rx_in = (mode == 1) ? line : tx_line;
    wire       rx_valid, rx_ferr, rx_busy;
    wire [7:0] rx_data;
    reg        last_tx;

    uart_tx #(.CLKS_PER_BIT(CLKS_PER_BIT)) u_tx (
        .clk(clk), .rst(rst), .in_valid_i(tx_valid), .in_ready_o(tx_ready), .in_data_i(tx_data),
        .tx_o(tx_line), .busy_o(tx_busy)
    );
    uart_rx #(.CLKS_PER_BIT(CLKS_PER_BIT)) u_rx (
        .clk(clk), .rst(rst), .rx_i(rx_in), .data_valid_o(rx_valid), .data_o(rx_data),
        .frame_err_o(rx_ferr), .busy_o(rx_busy)
    );

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_items)) $fatal(1, "need +n");
        if (!$value$plusargs("mode=%d", mode)) mode = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        $readmemh(in_file, items, 0, n_items - 1);
        fout = $fopen(out_file, "w");
        tx_valid = 0; tx_data = 0; line = 1; pos = 0; cyc = 0; quiet = 0; hold = 0;
        last_tx = 1;
        void'($urandom(seed));
        repeat (3) @(posedge clk);
        rst <= 0;
        $fwrite(fout, "tx 0 1\n");
    end

    always @(posedge clk) begin
        if (!rst) begin
            cyc = cyc + 1;
            if (tx_line != last_tx) begin
                $fwrite(fout, "tx %0d %0d\n", cyc, tx_line);
                last_tx = tx_line;
            end
            if (rx_valid) $fwrite(fout, "rx %0d %02x\n", cyc, rx_data);
            if (rx_ferr) $fwrite(fout, "ferr %0d\n", cyc);
            if (mode == 0) begin
                if (tx_valid && tx_ready) begin
                    $fwrite(fout, "acc %0d %02x\n", cyc, tx_data);
                    pos = pos + 1;
                end
                if (!tx_valid || tx_ready) begin
                    if (pos < n_items && ($urandom % 100) >= idle_pct) begin
                        tx_valid <= 1'b1;
                        tx_data  <= items[pos][7:0];
                    end else begin
                        tx_valid <= 1'b0;
                    end
                end
            end else begin
                if (hold == 0 && pos < n_items) begin
                    line <= items[pos][31];
                    hold = items[pos][30:0];
                    pos  = pos + 1;
                end
                if (hold > 0) hold = hold - 1;
                if (hold == 0 && pos >= n_items) line <= 1'b1;
            end
            if (pos >= n_items && hold == 0 && !tx_valid && !tx_busy && !rx_busy && rx_in)
                quiet = quiet + 1;
            else
                quiet = 0;
            if (quiet > 30 * CLKS_PER_BIT) begin
                $fwrite(fout, "end %0d\n", cyc);
                $fclose(fout);
                $finish;
            end
            if (cyc > 100000000) $fatal(1, "timeout");
        end
    end
endmodule
