// Testbench for ctx_ram and pipe_reg (tests/rtl/test_core_mt.py), both driven at random for +n
// cycles, seeded by +seed.
// ctx_ram (WIDTH 12, AW 3, NRD 3): each cycle a write with +we percent (random address and
// data, logged "w ADDR DATA") and random addresses on every read port, whose data is logged
// before the edge as "r PORT ADDR DATA".
// pipe_reg (WIDTH 12): a source offers a running number with +push percent, the sink takes
// with +pop percent; each word offered and taken is logged "p VALUE" / "o VALUE".
`timescale 1ns/1ps
module tb_ctx_ram;
    localparam integer WIDTH = 12;
    localparam integer AW = 3;
    localparam integer NRD = 3;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    integer n, seed, we_pct, push_pct, pop_pct, fout, cyc, j, next;
    reg took;
    reg [8*256-1:0] out_file;
    reg                  we;
    reg  [AW-1:0]        waddr;
    reg  [WIDTH-1:0]     wdata;
    reg  [NRD*AW-1:0]    raddr;
    wire [NRD*WIDTH-1:0] rdata;
    reg                  in_valid, out_ready;
    reg  [WIDTH-1:0]     in_data;
    wire                 in_ready, out_valid;
    wire [WIDTH-1:0]     out_data;

    ctx_ram #(.WIDTH(WIDTH), .AW(AW), .NRD(NRD)) u_ram (
        .clk(clk), .we_i(we), .waddr_i(waddr), .wdata_i(wdata), .raddr_i(raddr),
        .rdata_o(rdata));
    pipe_reg #(.WIDTH(WIDTH)) u_reg (
        .clk(clk), .rst(rst), .in_valid_i(in_valid), .in_ready_o(in_ready),
        .in_data_i(in_data), .out_valid_o(out_valid), .out_ready_i(out_ready),
        .out_data_o(out_data));

    initial begin
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("we=%d", we_pct)) we_pct = 50;
        if (!$value$plusargs("push=%d", push_pct)) push_pct = 70;
        if (!$value$plusargs("pop=%d", pop_pct)) pop_pct = 70;
        fout = $fopen(out_file, "w");
        void'($urandom(seed));
        we = 0; waddr = 0; wdata = 0; raddr = 0;
        in_valid = 0; in_data = 0; out_ready = 0; next = 0;
        repeat (3) @(posedge clk);
        @(negedge clk);
        rst = 0;
        for (cyc = 0; cyc < n; cyc = cyc + 1) begin
            @(negedge clk);
            we    = ($urandom % 100) < we_pct;
            waddr = $urandom;
            wdata = $urandom;
            raddr = $urandom;
            out_ready = ($urandom % 100) < pop_pct;
            // a source keeps its word offered until it is taken
            if (!in_valid) begin
                in_valid = ($urandom % 100) < push_pct;
                if (in_valid) begin
                    in_data = next[WIDTH-1:0];
                    next = next + 1;
                end
            end
            #1;
            for (j = 0; j < NRD; j = j + 1)
                $fwrite(fout, "r %0d %0d %0d\n", j, raddr[AW*j +: AW], rdata[WIDTH*j +: WIDTH]);
            if (we) $fwrite(fout, "w %0d %0d\n", waddr, wdata);
            took = in_valid && in_ready;
            if (took) $fwrite(fout, "p %0d\n", in_data);
            if (out_valid && out_ready) $fwrite(fout, "o %0d\n", out_data);
            @(posedge clk);
            #1;
            if (took) in_valid = 0;
        end
        $fclose(fout);
        $finish;
    end
endmodule
