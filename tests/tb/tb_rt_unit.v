// Testbench for the per-node units rt_box (UNIT = 0) and rt_tri (UNIT = 1). One vector per
// line of +in (640 bits, LSB first): o_x o_y o_z, then inv_x inv_y inv_z (rt_box) or d_x d_y
// d_z (rt_tri), tmin, tbest, then the 12 record words (bounds, or p0 e1 e2 n); each a 32-bit
// word with the float in its low W bits. The 12 words stream in with random gaps (+idle
// percent); the result is taken with random delay (+bp percent). One line per vector to
// +out: rt_box {hit1, hit0, tn1, tn0}; rt_tri {hit, v, u, t} (floats as 32-bit words).
`timescale 1ns/1ps
module tb_rt_unit;
    parameter integer UNIT = 0;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer RF_STYLE = 0;     // rt_tri's register file (0 flip-flops, 1 block RAM)
    localparam integer W = 1 + EXP_W + MAN_W;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [639:0] vec [0:(1<<17)-1];
    integer n, seed, idle_pct, bp_pct, fout, i, k, got;
    reg [8*256-1:0] in_file, out_file;

    reg  [W-1:0] ox, oy, oz, rx, ry, rz, tmin, tbest, word;
    reg          word_valid, res_ready;
    wire         word_ready, res_valid;
    wire [127:0] result;       // the output line, formatted per unit

    // the unit under test's arithmetic: one rt_fpu, as rt_core connects it
    `include "tb_fpu.vh"

    generate
        if (UNIT == 0) begin : g_box
            wire         hit0, hit1;
            wire [W-1:0] tn0, tn1;
            wire [31:0]  tn0_32 = tn0;   // zero-extended
            wire [31:0]  tn1_32 = tn1;
            rt_box #(.EXP_W(EXP_W), .MAN_W(MAN_W)) dut (
                .clk(clk), .rst(rst),
                .o_x_i(ox), .o_y_i(oy), .o_z_i(oz), .inv_x_i(rx), .inv_y_i(ry), .inv_z_i(rz),
                .tmin_i(tmin), .tbest_i(tbest),
                .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
                .res_valid_o(res_valid), .res_ready_i(res_ready),
                .hit0_o(hit0), .hit1_o(hit1), .tn0_o(tn0), .tn1_o(tn1),
                `include "tb_fpu_addmul_ports.vh"

            );
            assign result = {62'd0, hit1, hit0, tn1_32, tn0_32};
            assign f_div_valid = 1'b0;  // rt_box divides nothing
            assign f_div_a = {W{1'b0}};
            assign f_div_b = {W{1'b0}};
            assign f_div_tag = 1'b0;
            assign f_div_rready = 1'b1;
        end else begin : g_tri
            wire         hit;
            wire [W-1:0] t, u, v;
            wire [31:0]  t32 = t;        // zero-extended
            wire [31:0]  u32 = u;
            wire [31:0]  v32 = v;
            rt_tri #(.EXP_W(EXP_W), .MAN_W(MAN_W), .RF_STYLE(RF_STYLE)) dut (
                .clk(clk), .rst(rst),
                .o_x_i(ox), .o_y_i(oy), .o_z_i(oz), .d_x_i(rx), .d_y_i(ry), .d_z_i(rz),
                .tmin_i(tmin), .tbest_i(tbest),
                .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
                .res_valid_o(res_valid), .res_ready_i(res_ready),
                .res_hit_o(hit), .res_t_o(t), .res_u_o(u), .res_v_o(v),
                `include "tb_fpu_addmul_ports.vh"
                ,`include "tb_fpu_div_ports.vh"

            );
            assign result = {31'd0, hit, v32, u32, t32};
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
        void'($urandom(seed));
        $readmemh(in_file, vec, 0, n - 1);
        fout = $fopen(out_file, "w");
        word_valid = 0; res_ready = 0; word = 0;
        repeat (3) @(posedge clk);
        rst = 0;
        // Inputs change at the falling edge; a transfer is decided (and recorded) just
        // before the rising edge that performs it.
        for (i = 0; i < n; i = i + 1) begin
            @(negedge clk);
            ox = wd(vec[i], 0); oy = wd(vec[i], 1); oz = wd(vec[i], 2);
            rx = wd(vec[i], 3); ry = wd(vec[i], 4); rz = wd(vec[i], 5);
            tmin = wd(vec[i], 6); tbest = wd(vec[i], 7);
            k = 0;
            while (k < 12) begin
                word_valid = (($urandom % 100) >= idle_pct);
                word = wd(vec[i], 8 + k);
                #1;
                if (word_valid && word_ready) k = k + 1;
                @(negedge clk);
            end
            word_valid = 0;
            got = 0;
            while (!got) begin
                res_ready = (($urandom % 100) >= bp_pct);
                #1;
                if (res_valid && res_ready) begin
                    if (UNIT == 0) $fwrite(fout, "%x\n", result[65:0]);
                    else           $fwrite(fout, "%x\n", result[96:0]);
                    $fflush(fout);
                    got = 1;
                end
                @(negedge clk);
            end
            res_ready = 0;
        end
        $fclose(fout);
        $finish;
    end
endmodule
