// Testbench for rt_setup (tests/rtl/test_core_mt.py).
//
// Rays come from +in, one RAY_BYTES*8-bit hex record per line (the rt_core ray stream), and
// are offered with context id = their number mod 2^CW, with random idle cycles (+idle
// percent); the output takes them with random backpressure (+bp percent). Each result is a
// line of +out: {ctx[7:0], invalid, kz, ky, kx (2 bits each), inv_x, inv_y, inv_z, sx, sy
// (32-bit columns, float in the low W bits)} as hex, in the order they leave. The stream
// protocol is checked on the way (a stalled result stays valid and unchanged).
`timescale 1ns/1ps
module tb_rt_setup;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer INTERSECTOR = 1;
    parameter integer DIV_ROWS = 1;
    `include "rt_protocol.vh"
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer RW = RAY_BYTES * 8;
    localparam integer CW = 5;
    localparam integer OW = 8 + 8 + 5 * 32;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [RW-1:0] rays [0:(1<<16)-1];
    integer n, seed, idle_pct, bp_pct, fout, sent, got;
    reg [8*256-1:0] in_file, out_file;
    reg            src_valid, snk_ready, held_q;
    reg [RW-1:0]   src;
    reg [CW-1:0]   src_ctx;
    wire           in_ready, out_valid, invalid, busy;
    wire [CW-1:0]  ctx;
    wire [1:0]     kx, ky, kz;
    wire [W-1:0]   ix, iy, iz, sx, sy;
    wire [OW-1:0]  res = {{(8-CW){1'b0}}, ctx, 1'b0, invalid, kz, ky, kx,
                          {(32-W){1'b0}}, ix, {(32-W){1'b0}}, iy, {(32-W){1'b0}}, iz,
                          {(32-W){1'b0}}, sx, {(32-W){1'b0}}, sy};
    reg [OW-1:0]   held;

    rt_setup #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CW(CW), .DIV_ROWS(DIV_ROWS),
               .INTERSECTOR(INTERSECTOR), .RAY_W(RW)) dut (
        .clk(clk), .rst(rst), .in_valid_i(src_valid), .in_ready_o(in_ready), .ray_i(src),
        .ctx_i(src_ctx), .out_valid_o(out_valid), .out_ready_i(snk_ready), .ctx_o(ctx),
        .invalid_o(invalid), .inv_x_o(ix), .inv_y_o(iy), .inv_z_o(iz), .kx_o(kx), .ky_o(ky),
        .kz_o(kz), .sx_o(sx), .sy_o(sy), .busy_o(busy));

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        $readmemh(in_file, rays, 0, n - 1);
        fout = $fopen(out_file, "w");
        src_valid = 0; snk_ready = 0; sent = 0; got = 0; held_q = 0; src = 0; src_ctx = 0;
        void'($urandom(seed));
        repeat (3) @(posedge clk);
        rst = 0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            if (src_valid && in_ready) sent = sent + 1;
            if (!src_valid || in_ready) begin
                if (sent < n && ($urandom % 100) >= idle_pct) begin
                    src_valid <= 1;
                    src       <= rays[sent];
                    src_ctx   <= sent[CW-1:0];
                end else begin
                    src_valid <= 0;
                end
            end
            if (held_q && (!out_valid || res != held)) $fatal(1, "result changed while stalled");
            held_q <= out_valid && !snk_ready;
            held   <= res;
            if (out_valid && snk_ready) begin
                $fwrite(fout, "%0x\n", res);
                got = got + 1;
                if (got == n) begin
                    $fclose(fout);
                    $finish;
                end
            end
            snk_ready <= ($urandom % 100) >= bp_pct;
        end
    end
endmodule
