// Testbench for the per-node units rt_box (UNIT = 0), rt_tri (UNIT = 1) and rt_tri_wt
// (UNIT = 2), each on one rt_fpu as rt_core connects it. One vector per line of +in (640 bits,
// LSB first): o_x o_y o_z, then inv_x inv_y inv_z (rt_box) or d_x d_y d_z (intersectors),
// tmin, tbest, then the 12 record words (bounds; p0 e1 e2 n; p0 p1 p2 n); each a 32-bit word
// with the float in its low W bits.
// Per vector: with +restart percent probability a decoy ray (the direction bits inverted) is
// presented and started first, and the real ray is started 0..63 cycles later (so rt_tri_wt's
// shear setup restarts while its division is in flight); then ray_start is pulsed (only
// rt_tri_wt has that input), +settle cycles pass, and the 12 words stream in with random gaps
// (+idle percent); the result is taken with random delay (+bp percent), and with +fstall
// percent the handshakes with the rt_fpu are blocked at random. One line per vector
// to +out: rt_box {hit1, hit0, tn1, tn0}; intersectors {hit, v, u, t} (floats as 32-bit
// words). At the end a line on stdout: "cycles hit <cycles> <n> miss <cycles> <n>": cycles
// from the first word accepted to the result valid, summed over hits (rt_box: either child)
// and misses.
`timescale 1ns/1ps
module tb_rt_unit;
    parameter integer UNIT = 0;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer RF_STYLE = 0;     // rt_tri's register file (0 flip-flops, 1 block RAM)
    parameter integer DIV_BITS = 1;     // rt_fpu's divider: quotient bits per cycle
    localparam integer W = 1 + EXP_W + MAN_W;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [639:0] vec [0:(1<<17)-1];
    integer n, seed, idle_pct, bp_pct, restart_pct, settle, fstall_pct, fout, i, k, got, wait_n;
    longint cyc = 0, t_first = 0, hit_cyc = 0, miss_cyc = 0, n_hit = 0, n_miss = 0;
    reg [8*256-1:0] in_file, out_file;

    reg  [W-1:0] ox, oy, oz, rx, ry, rz, tmin, tbest, word;
    reg          word_valid, res_ready, start;
    wire         word_ready, res_valid, any_hit;
    wire [127:0] result;       // the output line, formatted per unit

    always @(posedge clk) cyc <= cyc + 1;

    // ------------------------------------------------------------ the unit's arithmetic
    wire         f_add_valid, f_add_ready, f_add_sub, f_add_rvalid, f_add_rready;
    wire [W-1:0] f_add_a, f_add_b, f_add_y;
    wire [4:0]   f_add_tag, f_add_rtag;
    wire         f_mul_valid, f_mul_ready, f_mul_rvalid, f_mul_rready;
    wire [W-1:0] f_mul_a, f_mul_b, f_mul_y;
    wire [4:0]   f_mul_tag, f_mul_rtag;
    wire         f_div_valid, f_div_ready, f_div_rvalid, f_div_rready;
    wire [W-1:0] f_div_a, f_div_b, f_div_y;
    wire         f_div_tag;
    wire [1:0]   f_div_rtag;
    // +fstall percent: each cycle, each of the six request / result handshakes between the
    // unit and its rt_fpu is blocked at random (both sides see it: valid and ready gated)
    reg  [5:0]   stl_q = 6'd0;
    wire         f_add_ready_u, f_add_rvalid_u, f_mul_ready_u, f_mul_rvalid_u;
    wire         f_div_ready_u, f_div_rvalid_u;
    assign f_add_ready  = f_add_ready_u  && !stl_q[0];
    assign f_add_rvalid = f_add_rvalid_u && !stl_q[1];
    assign f_mul_ready  = f_mul_ready_u  && !stl_q[2];
    assign f_mul_rvalid = f_mul_rvalid_u && !stl_q[3];
    assign f_div_ready  = f_div_ready_u  && !stl_q[4];
    assign f_div_rvalid = f_div_rvalid_u && !stl_q[5];
    always @(posedge clk) begin
        for (int s = 0; s < 6; s++) stl_q[s] <= (($urandom % 100) < fstall_pct);
    end
    // rt_fpu's port field by field (rt_fpu_port.vh: add, mul, div at positions 0, 1, 2)
    wire [3*(2*W+3)+12-1:0] fu_req = {{1'b0, f_div_tag}, f_mul_tag, f_add_tag,
        f_div_rready && !stl_q[5], f_mul_rready && !stl_q[3], f_add_rready && !stl_q[1],
        2'b00, f_add_sub, f_div_b, f_mul_b, f_add_b, f_div_a, f_mul_a, f_add_a,
        f_div_valid && !stl_q[4], f_mul_valid && !stl_q[2], f_add_valid && !stl_q[0]};
    wire [3*(W+2)+12-1:0]   fu_rsp;
    assign {f_div_rtag, f_mul_rtag, f_add_rtag, f_div_y, f_mul_y, f_add_y,
            f_div_rvalid_u, f_mul_rvalid_u, f_add_rvalid_u,
            f_div_ready_u, f_mul_ready_u, f_add_ready_u} = fu_rsp;
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
             .DIV_BITS(DIV_BITS), .UNITS(3), .TAG_W(5), .DTAG_W(2)) u_fpu (
        .clk(clk), .rst(rst), .fq_i(fu_req), .fr_o(fu_rsp));

    // the unit's client port (rt_fpu_bus.vh; rt_box's divider fields are idle)
    `include "rt_fpu_bus.vh"
    wire [FQ_W-1:0] fq;
    wire [FR_W-1:0] fr = fr_pack(f_add_ready, f_add_rvalid, f_add_y, f_add_rtag, f_mul_ready,
                                 f_mul_rvalid, f_mul_y, f_mul_rtag, f_div_ready, f_div_rvalid,
                                 f_div_y, f_div_rtag[0]);
    assign {f_div_rready, f_div_tag, f_div_b, f_div_a, f_div_valid, f_mul_rready, f_mul_tag,
            f_mul_b, f_mul_a, f_mul_valid, f_add_rready, f_add_tag, f_add_sub, f_add_b,
            f_add_a, f_add_valid} = fq;

    // ------------------------------------------------------------ the unit under test
    // the ray operand: o, d (rt_box: 1/d), tmin, tbest, word k at [k*W +: W]
    wire [8*W-1:0] ray = {tbest, tmin, rz, ry, rx, oz, oy, ox};
    generate
        if (UNIT == 0) begin : g_box
            wire         hit0, hit1;
            wire [W-1:0] tn0, tn1;
            wire [31:0]  tn0_32 = tn0;   // zero-extended
            wire [31:0]  tn1_32 = tn1;
            rt_box #(.EXP_W(EXP_W), .MAN_W(MAN_W)) dut (
                .clk(clk), .rst(rst),
                .ray_i(ray),
                .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
                .res_valid_o(res_valid), .res_ready_i(res_ready),
                .res_o({tn1, tn0, hit1, hit0}),
                .fpu_q_o(fq), .fpu_r_i(fr)
            );
            assign result  = {62'd0, hit1, hit0, tn1_32, tn0_32};
            assign any_hit = hit0 || hit1;
        end else begin : g_tri
            wire         hit;
            wire [W-1:0] t, u, v;
            wire [31:0]  t32 = t;        // zero-extended
            wire [31:0]  u32 = u;
            wire [31:0]  v32 = v;
            if (UNIT == 2) begin : g_wt
                rt_tri_wt #(.EXP_W(EXP_W), .MAN_W(MAN_W)) dut (
                    .clk(clk), .rst(rst), .ray_start_i(start),
                    .ray_i(ray),
                    .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
                    .res_valid_o(res_valid), .res_ready_i(res_ready),
                    .res_o({v, u, t, hit}),
                    .fpu_q_o(fq), .fpu_r_i(fr)
                );
            end else begin : g_mt
                rt_tri #(.EXP_W(EXP_W), .MAN_W(MAN_W), .RF_STYLE(RF_STYLE)) dut (
                    .clk(clk), .rst(rst), .ray_start_i(start),
                    .ray_i(ray),
                    .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
                    .res_valid_o(res_valid), .res_ready_i(res_ready),
                    .res_o({v, u, t, hit}),
                    .fpu_q_o(fq), .fpu_r_i(fr)
                );
            end
            assign result  = {31'd0, hit, v32, u32, t32};
            assign any_hit = hit;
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
        if (!$value$plusargs("fstall=%d", fstall_pct)) fstall_pct = 0;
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
            if (restart_pct > 0 && ($urandom % 100) < restart_pct) begin
                rx = ~wd(vec[i], 3); ry = ~wd(vec[i], 4); rz = ~wd(vec[i], 5);
                start = 1;
                @(negedge clk);
                start = 0;
                wait_n = $urandom % 64;
                repeat (wait_n) @(negedge clk);
            end
            rx = wd(vec[i], 3); ry = wd(vec[i], 4); rz = wd(vec[i], 5);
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
        $display("cycles hit %0d %0d miss %0d %0d", hit_cyc, n_hit, miss_cyc, n_miss);
        $finish;
    end

    // latency bookkeeping: first word accepted -> result valid (first cycle it is offered)
    reg res_seen = 0;
    always @(posedge clk) begin
        if (res_valid && !res_seen) begin
            if (any_hit) begin hit_cyc <= hit_cyc + (cyc - t_first); n_hit <= n_hit + 1; end
            else         begin miss_cyc <= miss_cyc + (cyc - t_first); n_miss <= n_miss + 1; end
        end
        res_seen <= res_valid && !(res_ready);
    end
endmodule
