// Testbench for sync_fifo: streams N words from a hex file into the FIFO with random idle
// cycles on the input (+idle percent) and random backpressure on the output (+bp percent),
// and writes one line per clock cycle to +out:
//   in_valid in_ready out_valid out_ready count out_data
// (all hex, sampled just before the rising edge), so the Python side can check order, loss,
// duplication, count_o and the valid/ready rules itself. Finishes after all N words came out
// and a few drain cycles, or at a cycle limit (the last line then says "timeout").
`timescale 1ns/1ps
module tb_sync_fifo;
    parameter integer WIDTH = 8;
    parameter integer DEPTH = 16;
    localparam integer CW = $clog2(DEPTH) + 1;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [WIDTH-1:0] words [0:(1<<16)-1];
    integer n_words, seed, idle_pct, bp_pct, fout, sent, got, cyc, drain;
    reg [8*256-1:0] in_file, out_file;

    reg              in_valid;
    wire             in_ready;
    reg  [WIDTH-1:0] in_data;
    wire             out_valid;
    reg              out_ready;
    wire [WIDTH-1:0] out_data;
    wire [CW-1:0]    count;

    sync_fifo #(.WIDTH(WIDTH), .DEPTH(DEPTH)) dut (
        .clk(clk), .rst(rst),
        .in_valid_i(in_valid), .in_ready_o(in_ready), .in_data_i(in_data),
        .out_valid_o(out_valid), .out_ready_i(out_ready), .out_data_o(out_data),
        .count_o(count)
    );

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_words)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        $readmemh(in_file, words, 0, n_words - 1);
        fout = $fopen(out_file, "w");
        in_valid = 0; out_ready = 0; in_data = 0;
        sent = 0; got = 0; cyc = 0; drain = 0;
        void'($urandom(seed));
        repeat (3) @(posedge clk);
        rst <= 0;
    end

    // Stimulus and log. Everything the DUT reads is assigned with <= on the rising edge, so
    // the values logged here are exactly those the DUT sampled at this edge.
    always @(posedge clk) begin
        if (!rst) begin
            cyc = cyc + 1;
            $fwrite(fout, "%0x %0x %0x %0x %0x %0x\n", in_valid, in_ready, out_valid, out_ready,
                    count, out_data);
            if (in_valid && in_ready) sent = sent + 1;
            if (out_valid && out_ready) got = got + 1;
            // source: hold valid and data until accepted, then maybe idle
            if (!in_valid || in_ready) begin
                if (sent < n_words && ($urandom % 100) >= idle_pct) begin
                    in_valid <= 1'b1;
                    in_data  <= words[sent];
                end else begin
                    in_valid <= 1'b0;
                    in_data  <= ~in_data;      // garbage while idle
                end
            end
            out_ready <= ($urandom % 100) >= bp_pct;
            if (got >= n_words) drain = drain + 1;
            if (drain == 8) begin
                $fclose(fout);
                $finish;
            end
            if (cyc > 200 * n_words + 1000) begin
                $fwrite(fout, "timeout\n");
                $fclose(fout);
                $finish;
            end
        end
    end
endmodule
