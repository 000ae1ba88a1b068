// Testbench for the pipelined units of the many-rays-in-flight core, one per build:
// UNIT = 0 fp_div_pipe (ROWS rows per stage), UNIT = 1 rt_box_pipe (ADD_STAGES, MUL_STAGES),
// UNIT = 2 rt_tri_wt_pipe (ADD_STAGES, MUL_STAGES, ROWS for its divider), UNIT = 3
// rt_tri_pipe (the same parameters); FOLD folds the box and triangle units (fp_lanes).
//
// Operations come from +in, one 640-bit hex word per line of 20 32-bit columns, column k at
// bits 32k (floats in the low W bits of their column):
//   fp_div_pipe: a b (the other columns unused);
//   rt_box_pipe: o_x o_y o_z inv_x inv_y inv_z tmin tbest, then the 12 bounds of the node;
//   rt_tri_wt_pipe: o_x o_y o_z {kz, ky, kx} (2 bits each) sx sy sz tmin, then p0 p1 p2;
//   rt_tri_pipe: o_x o_y o_z d_x d_y d_z tmin, then the 12 record words p0 e1 e2 n.
// Results go to +out, one hex word per line: the tag of operation i (i mod 2^16) in bits
// 129..114 above a 114-bit payload:
//   fp_div_pipe: y[31:0];
//   rt_box_pipe: {hit1, hit0, tn1[31:0], tn0[31:0]};
//   rt_tri_wt_pipe, rt_tri_pipe: {hit, v[31:0], u[31:0], t[31:0]};
// then a line "cycles C": the cycles from the first accepted operation to the last result.
// Random idle cycles on the input (+idle percent) and backpressure on the output (+bp
// percent), seeded by +seed. The stream protocol is checked on the way: a result that is
// valid and not taken must stay valid and unchanged until it is taken.
`timescale 1ns/1ps
module tb_pipe_unit;
    parameter integer UNIT = 0;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ROWS = 1;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer FOLD = 1;          // the units' FOLD (fp_lanes folding)
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer TW = 16;
    localparam integer PW = 114;
    localparam integer RW = TW + PW;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg  [639:0] vec [0:(1<<18)-1];
    integer n_ops, seed, idle_pct, bp_pct, fout, sent, got, k;
    reg [8*256-1:0] in_file, out_file;
    longint cycles = 0, t_first = -1;

    reg            src_valid;
    reg  [639:0]   src;
    reg  [TW-1:0]  src_tag;
    reg            snk_ready;
    wire           in_ready, out_valid;
    wire [RW-1:0]  res;
    reg            held_q;
    reg  [RW-1:0]  held;

    generate
        if (UNIT == 0) begin : g_div
            wire [W-1:0]  y;
            wire [TW-1:0] tag;
            fp_div_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ROWS(ROWS), .TAG_W(TW)) dut (
                .clk(clk), .rst(rst), .in_valid_i(src_valid), .in_ready_o(in_ready),
                .a_i(src[0 +: W]), .b_i(src[32 +: W]), .tag_i(src_tag),
                .out_valid_o(out_valid), .out_ready_i(snk_ready), .y_o(y), .tag_o(tag));
            assign res = {tag, {(PW-W){1'b0}}, y};
        end else if (UNIT == 1) begin : g_box
            wire           hit0, hit1;
            wire [W-1:0]   tn0, tn1;
            wire [TW-1:0]  tag;
            reg  [12*W-1:0] bounds;
            reg  [8*W-1:0]  ray;
            always @* begin
                for (k = 0; k < 12; k = k + 1) bounds[W*k +: W] = src[32*(8+k) +: W];
                for (k = 0; k < 8; k = k + 1) ray[W*k +: W] = src[32*k +: W];
            end
            rt_box_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                          .MUL_STAGES(MUL_STAGES), .FOLD(FOLD), .TAG_W(TW)) dut (
                .clk(clk), .rst(rst), .in_valid_i(src_valid), .in_ready_o(in_ready),
                .ray_i(ray), .bounds_i(bounds),
                .tag_i(src_tag), .out_valid_o(out_valid), .out_ready_i(snk_ready),
                .res_o({tn1, tn0, hit1, hit0}), .tag_o(tag));
            assign res = {tag, {(PW-66){1'b0}}, hit1, hit0, {(32-W){1'b0}}, tn1,
                          {(32-W){1'b0}}, tn0};
        end else if (UNIT == 3) begin : g_tri_mt
            wire            hit;
            wire [W-1:0]    t, u, v;
            wire [TW-1:0]   tag;
            reg  [12*W-1:0] rec;
            reg  [7*W-1:0]  ray;
            always @* begin
                for (k = 0; k < 12; k = k + 1) rec[W*k +: W] = src[32*(7+k) +: W];
                for (k = 0; k < 7; k = k + 1) ray[W*k +: W] = src[32*k +: W];
            end
            rt_tri_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                          .MUL_STAGES(MUL_STAGES), .DIV_ROWS(ROWS), .FOLD(FOLD),
                          .TAG_W(TW)) dut (
                .clk(clk), .rst(rst), .in_valid_i(src_valid), .in_ready_o(in_ready),
                .ray_i(ray), .k_i(6'd0), .rec_i(rec), .tag_i(src_tag),
                .out_valid_o(out_valid), .out_ready_i(snk_ready),
                .res_o({v, u, t, hit}), .tag_o(tag));
            assign res = {tag, {(PW-97){1'b0}}, hit, {(32-W){1'b0}}, v, {(32-W){1'b0}}, u,
                          {(32-W){1'b0}}, t};
        end else begin : g_tri
            wire           hit;
            wire [W-1:0]   t, u, v;
            wire [TW-1:0]  tag;
            reg  [12*W-1:0] rec;
            reg  [7*W-1:0] ray;
            always @* begin
                for (k = 0; k < 12; k = k + 1) rec[W*k +: W] = src[32*(8+k) +: W];  // n unused
                // o at words 0..2, the shear constants at 4..6, tmin at 7
                for (k = 0; k < 7; k = k + 1) ray[W*k +: W] = src[32*(k < 3 ? k : k + 1) +: W];
            end
            rt_tri_wt_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES),
                             .MUL_STAGES(MUL_STAGES), .DIV_ROWS(ROWS), .FOLD(FOLD),
                             .TAG_W(TW)) dut (
                .clk(clk), .rst(rst), .in_valid_i(src_valid), .in_ready_o(in_ready),
                .ray_i(ray), .k_i(src[96 +: 6]), .rec_i(rec), .tag_i(src_tag),
                .out_valid_o(out_valid), .out_ready_i(snk_ready),
                .res_o({v, u, t, hit}), .tag_o(tag));
            assign res = {tag, {(PW-97){1'b0}}, hit, {(32-W){1'b0}}, v, {(32-W){1'b0}}, u,
                          {(32-W){1'b0}}, t};
        end
    endgenerate

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_ops)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        $readmemh(in_file, vec, 0, n_ops - 1);
        fout = $fopen(out_file, "w");
        src_valid = 0; snk_ready = 0; sent = 0; got = 0; held_q = 0; src = 0;
        void'($urandom(seed));
        repeat (3) @(posedge clk);
        rst = 0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            cycles <= cycles + 1;
            // source: the next operation once the offered one is taken
            if (src_valid && in_ready) begin
                if (t_first < 0) t_first = cycles;
                sent = sent + 1;
            end
            if (!src_valid || in_ready) begin
                if (sent < n_ops && ($urandom % 100) >= idle_pct) begin
                    src_valid <= 1;
                    src       <= vec[sent];
                    src_tag   <= sent[TW-1:0];
                end else begin
                    src_valid <= 0;
                end
            end
            // protocol: a stalled result stays valid and unchanged
            if (held_q && (!out_valid || res != held)) $fatal(1, "result changed while stalled");
            held_q <= out_valid && !snk_ready;
            held   <= res;
            if (out_valid && snk_ready) begin
                $fwrite(fout, "%033x\n", res);
                got = got + 1;
                if (got == n_ops) begin
                    $fwrite(fout, "cycles %0d\n", cycles - t_first + 1);
                    $fclose(fout);
                    $finish;
                end
            end
            snk_ready <= ($urandom % 100) >= bp_pct;
        end
    end
endmodule
