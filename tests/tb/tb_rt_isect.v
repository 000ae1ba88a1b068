// Testbench for the intersectors rt_tri (ISECT = 0) and rt_tri_wt (ISECT = 1): one vector per
// line of +in (640 bits, LSB first: o_x o_y o_z d_x d_y d_z tmin tbest, then the 12 triangle
// words, p0 e1 e2 n or p0 p1 p2 n; each a 32-bit word with the float in its low W bits).
// Per vector: with +restart percent probability a decoy ray (the direction bits inverted) is
// presented and started first, and the real ray is started 0..63 cycles later (so the
// watertight shear setup restarts while its division is in flight); then ray_start is
// pulsed (rt_tri has no such input), +settle cycles pass, and the words stream in with random
// gaps (+idle percent); the
// result is taken with random delay (+bp percent). One line per vector to +out:
// {hit, v, u, t} (floats as 32-bit words). At the end a line on stdout:
// "tri_cycles hit <cycles> <n> miss <cycles> <n>": cycles from the first word accepted to the
// result valid, summed over hits and misses.
`timescale 1ns/1ps
module tb_rt_isect;
    parameter integer ISECT = 1;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer RF_STYLE = 0;     // rt_tri's register file (0 flip-flops, 1 block RAM)
    localparam integer W = 1 + EXP_W + MAN_W;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [639:0] vec [0:(1<<17)-1];
    integer n, seed, idle_pct, bp_pct, restart_pct, settle, fout, i, k, got, wait_n;
    longint cyc = 0, t_first = 0, hit_cyc = 0, miss_cyc = 0, n_hit = 0, n_miss = 0;
    reg [8*256-1:0] in_file, out_file;

    reg  [W-1:0] ox, oy, oz, dx, dy, dz, tmin, tbest, word;
    reg          word_valid, res_ready, start;
    wire         word_ready, res_valid, hit;
    wire [W-1:0] t, u, v;
    wire [31:0]  t32 = t;    // zero-extended
    wire [31:0]  u32 = u;
    wire [31:0]  v32 = v;

    // the unit under test's arithmetic: one rt_fpu, as rt_core connects it
    `include "tb_fpu.vh"

    always @(posedge clk) cyc <= cyc + 1;

    generate
        if (ISECT == 1) begin : g_wt
            rt_tri_wt #(.EXP_W(EXP_W), .MAN_W(MAN_W)) dut (
                .clk(clk), .rst(rst), .ray_start_i(start),
                .o_x_i(ox), .o_y_i(oy), .o_z_i(oz), .d_x_i(dx), .d_y_i(dy), .d_z_i(dz),
                .tmin_i(tmin), .tbest_i(tbest),
                .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
                .res_valid_o(res_valid), .res_ready_i(res_ready),
                .res_hit_o(hit), .res_t_o(t), .res_u_o(u), .res_v_o(v),
                `include "tb_fpu_addmul_ports.vh"
                ,`include "tb_fpu_div_ports.vh"

            );
        end else begin : g_mt
            rt_tri #(.EXP_W(EXP_W), .MAN_W(MAN_W), .RF_STYLE(RF_STYLE)) dut (
                .clk(clk), .rst(rst),
                .o_x_i(ox), .o_y_i(oy), .o_z_i(oz), .d_x_i(dx), .d_y_i(dy), .d_z_i(dz),
                .tmin_i(tmin), .tbest_i(tbest),
                .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
                .res_valid_o(res_valid), .res_ready_i(res_ready),
                .res_hit_o(hit), .res_t_o(t), .res_u_o(u), .res_v_o(v),
                `include "tb_fpu_addmul_ports.vh"
                ,`include "tb_fpu_div_ports.vh"

            );
        end
    endgenerate

    function [W-1:0] wd;
        input [639:0] x;
        input integer idx;
        wd = x[32*idx +: W];
    endfunction

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "+in missing");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "+out missing");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "+n missing");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (!$value$plusargs("restart=%d", restart_pct)) restart_pct = 0;
        if (!$value$plusargs("settle=%d", settle)) settle = 0;
        void'($urandom(seed));
        $readmemh(in_file, vec, 0, n - 1);
        fout = $fopen(out_file, "w");
        word_valid = 0; res_ready = 0; word = 0; start = 0;
        repeat (3) @(posedge clk);
        rst = 0;
        // Inputs change at the falling edge; a transfer is decided (and recorded) just
        // before the rising edge that performs it.
        for (i = 0; i < n; i = i + 1) begin
            @(negedge clk);
            ox = wd(vec[i], 0); oy = wd(vec[i], 1); oz = wd(vec[i], 2);
            tmin = wd(vec[i], 6); tbest = wd(vec[i], 7);
            if (($urandom % 100) < restart_pct) begin
                dx = ~wd(vec[i], 3); dy = ~wd(vec[i], 4); dz = ~wd(vec[i], 5);
                start = 1;
                @(negedge clk);
                start = 0;
                wait_n = $urandom % 64;
                repeat (wait_n) @(negedge clk);
            end
            dx = wd(vec[i], 3); dy = wd(vec[i], 4); dz = wd(vec[i], 5);
            start = 1;
            @(negedge clk);
            start = 0;
            repeat (settle) @(negedge clk);
            k = 0;
            while (k < 12) begin
                word_valid = (($urandom % 100) >= idle_pct);
                word = wd(vec[i], 8 + k);
                #1;
                if (word_valid && word_ready) begin
                    if (k == 0) t_first = cyc;
                    k = k + 1;
                end
                @(negedge clk);
            end
            word_valid = 0;
            got = 0;
            while (!got) begin
                res_ready = (($urandom % 100) >= bp_pct);
                #1;
                if (res_valid && res_ready) begin
                    $fwrite(fout, "%x\n", {hit, v32, u32, t32});
                    $fflush(fout);
                    got = 1;
                end
                @(negedge clk);
            end
            res_ready = 0;
        end
        $fclose(fout);
        $display("tri_cycles hit %0d %0d miss %0d %0d", hit_cyc, n_hit, miss_cyc, n_miss);
        $finish;
    end

    // latency bookkeeping: first word accepted -> result valid (first cycle it is offered)
    reg res_seen = 0;
    always @(posedge clk) begin
        if (res_valid && !res_seen) begin
            if (hit) begin hit_cyc <= hit_cyc + (cyc - t_first); n_hit <= n_hit + 1; end
            else     begin miss_cyc <= miss_cyc + (cyc - t_first); n_miss <= n_miss + 1; end
        end
        res_seen <= res_valid && !(res_ready);
    end
endmodule
