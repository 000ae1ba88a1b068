// Testbench for rt_queue (tests/rtl/test_core_mt.py): NIN push ports offer words at random
// (+push percent per port, only while in_ready_o), the sink takes at random (+pop percent),
// for +n cycles, seeded by +seed. Each cycle's pushes are logged as "p VALUE" in port order
// and each word taken as "o VALUE"; count_o as "c COUNT" every cycle. Values are a running
// number, so the order of the words is visible.
`timescale 1ns/1ps
module tb_rt_queue;
    parameter integer NIN = 4;
    parameter integer DEPTH = 8;
    parameter integer INIT_FULL = 0;
    localparam integer WIDTH = 12;
    localparam integer AW = $clog2(DEPTH);

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    integer n, seed, push_pct, pop_pct, fout, cyc, j, next;
    reg [8*256-1:0] out_file;
    reg  [NIN-1:0]       in_valid;
    reg  [NIN*WIDTH-1:0] in_data;
    reg                  out_ready;
    wire                 in_ready, out_valid;
    wire [WIDTH-1:0]     out_data;
    wire [AW:0]          count;

    rt_queue #(.WIDTH(WIDTH), .DEPTH(DEPTH), .INIT_FULL(INIT_FULL), .NIN(NIN)) dut (
        .clk(clk), .rst(rst), .in_valid_i(in_valid), .in_ready_o(in_ready),
        .in_data_i(in_data), .out_valid_o(out_valid), .out_ready_i(out_ready),
        .out_data_o(out_data), .count_o(count));

    initial begin
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("push=%d", push_pct)) push_pct = 30;
        if (!$value$plusargs("pop=%d", pop_pct)) pop_pct = 60;
        fout = $fopen(out_file, "w");
        void'($urandom(seed));
        in_valid = 0; in_data = 0; out_ready = 0; next = 1000;
        repeat (3) @(posedge clk);
        @(negedge clk);
        rst = 0;
        for (cyc = 0; cyc < n; cyc = cyc + 1) begin
            @(negedge clk);
            out_ready = ($urandom % 100) < pop_pct;
            #1;
            for (j = 0; j < NIN; j = j + 1) begin
                in_valid[j] = in_ready && (($urandom % 100) < push_pct);
                if (in_valid[j]) begin
                    in_data[WIDTH*j +: WIDTH] = next[WIDTH-1:0];
                    next = next + 1;
                end
            end
            #1;
            $fwrite(fout, "c %0d\n", count);
            for (j = 0; j < NIN; j = j + 1)
                if (in_valid[j]) $fwrite(fout, "p %0d\n", in_data[WIDTH*j +: WIDTH]);
            if (out_valid && out_ready) $fwrite(fout, "o %0d\n", out_data);
            @(posedge clk);
        end
        $fclose(fout);
        $finish;
    end
endmodule
