// Testbench for rt_raygen with its own rt_fpu (fp_add and fp_mul).
//
// +cfg: 11 hex words (seed, jitter, c00 x y z, du x y z, dv x y z; floats in the low W bits);
// +in: one 96-bit hex word per request {pix[31:0], x[15:0], y[15:0], sample[15:0], 16'd0};
// +out: one 112-bit hex word per ray {tag[15:0], dx[31:0], dy[31:0], dz[31:0]}, then
// "cycles C". The request source idles at random (+idle percent), the ray sink applies random
// backpressure (+bp percent) and the FP units' issue ports are stalled at random (+fpstall
// percent), seeded by +seed. A ray that is valid and not taken must stay valid and unchanged.
`timescale 1ns/1ps
module tb_rt_raygen;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer X_W = 10;
    parameter integer Y_W = 12;
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer TAG_W = 5;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg  [31:0] cfg [0:10];
    reg  [95:0] vec [0:(1<<16)-1];
    integer n_req, seed, idle_pct, bp_pct, fp_pct, fout, sent, got;
    reg [8*256-1:0] cfg_file, in_file, out_file;
    longint cycles = 0, t_first = -1, stall = 0;

    reg              src_valid;
    reg  [95:0]      src_word;
    reg  [TAG_W-1:0] src_tag;
    reg              snk_ready;
    reg              fp_go;

    wire             req_ready, ray_valid;
    wire [W-1:0]     dx, dy, dz;
    wire [TAG_W-1:0] ray_tag;
    // the issue ports stall at random: unit u's request valid and ready gated by fp_go
    // (rt_fpu_port.vh: the valid bits are the request's low field, the readies the response's)
    wire [2*(2*W+3+4)-1:0] dut_fq;
    wire [2*(W+2+4)-1:0]   fpu_fr;
    wire [2*(2*W+3+4)-1:0] fpu_fq = {dut_fq[2*(2*W+3+4)-1:2], dut_fq[1:0] & {2{fp_go}}};
    wire [2*(W+2+4)-1:0]   dut_fr = {fpu_fr[2*(W+2+4)-1:2], fpu_fr[1:0] & {2{fp_go}}};

    rt_raygen #(.EXP_W(EXP_W), .MAN_W(MAN_W), .X_W(X_W), .Y_W(Y_W), .TAG_W(TAG_W)) dut (
        .clk(clk), .rst(rst), .seed_i(cfg[0]), .jitter_i(cfg[1][0]),
        .c00_x_i(cfg[2][W-1:0]), .c00_y_i(cfg[3][W-1:0]), .c00_z_i(cfg[4][W-1:0]),
        .du_x_i(cfg[5][W-1:0]), .du_y_i(cfg[6][W-1:0]), .du_z_i(cfg[7][W-1:0]),
        .dv_x_i(cfg[8][W-1:0]), .dv_y_i(cfg[9][W-1:0]), .dv_z_i(cfg[10][W-1:0]),
        .req_valid_i(src_valid), .req_ready_o(req_ready), .req_pix_i(src_word[95:64]),
        .req_x_i(src_word[48 +: X_W]), .req_y_i(src_word[32 +: Y_W]),
        .req_sample_i(src_word[31:16]), .req_tag_i(src_tag),
        .ray_valid_o(ray_valid), .ray_ready_i(snk_ready), .ray_d_x_o(dx), .ray_d_y_o(dy),
        .ray_d_z_o(dz), .ray_tag_o(ray_tag),
        .fq_o(dut_fq), .fr_i(dut_fr));
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
              .UNITS(2), .TAG_W(4)) u_fpu (
        .clk(clk), .rst(rst), .fq_i(fpu_fq), .fr_o(fpu_fr));

    initial begin
        if (!$value$plusargs("cfg=%s", cfg_file)) $fatal(1, "need +cfg");
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_req)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (!$value$plusargs("fpstall=%d", fp_pct)) fp_pct = 0;
        $readmemh(cfg_file, cfg, 0, 10);
        $readmemh(in_file, vec, 0, n_req - 1);
        fout = $fopen(out_file, "w");
        src_valid = 0; src_word = 0; src_tag = 0; snk_ready = 0; fp_go = 1;
        sent = 0; got = 0;
        void'($urandom(seed));
        repeat (4) @(posedge clk);
        rst = 0;
    end

    // request source (valid never depends on ready; data held until the transfer)
    always @(posedge clk) begin
        cycles <= cycles + 1;
        if (!rst) begin
            if (src_valid && req_ready) begin
                if (t_first < 0) t_first = cycles;
                sent = sent + 1;
                src_valid <= 0;
            end
            if ((!src_valid || req_ready) && sent < n_req && ($urandom % 100) >= idle_pct) begin
                src_valid <= 1;
                src_word <= vec[sent];
                src_tag <= sent[TAG_W-1:0];
            end
            snk_ready <= ($urandom % 100) >= bp_pct;
            fp_go <= ($urandom % 100) >= fp_pct;
        end
    end

    // ray sink and stream-protocol check
    reg           held_valid = 0;
    reg [111:0]   held_word;
    wire [111:0]  out_word = {{(16-TAG_W){1'b0}}, ray_tag, {(32-W){1'b0}}, dx,
                              {(32-W){1'b0}}, dy, {(32-W){1'b0}}, dz};
    always @(posedge clk) begin
        if (!rst) begin
            if (held_valid && !(ray_valid && out_word == held_word))
                $fatal(1, "ray %0d dropped or changed while stalled", got);
            held_valid <= ray_valid && !snk_ready;
            held_word <= out_word;
            if (ray_valid && snk_ready) begin
                $fwrite(fout, "%028x\n", out_word);
                got = got + 1;
                stall = 0;
                if (got == n_req) begin
                    $fwrite(fout, "cycles %0d\n", cycles - t_first);
                    $fclose(fout);
                    $finish;
                end
            end else begin
                stall = stall + 1;
                if (stall > 100000) $fatal(1, "no ray for 100000 cycles (got %0d)", got);
            end
        end
    end
endmodule
