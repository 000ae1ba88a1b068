// Testbench for rt_srgb: values from +in (one hex word per line) through the table with
// random input gaps (+gap percent) and output stalls (+stall percent); each code leaves as
// "TAG CODE" in hex on +out. The tag is the value's index (low 16 bits).
`timescale 1ns/1ps
module tb_srgb;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    `include "rt_srgb_rom.vh"
    localparam integer W = 1 + EXP_W + MAN_W;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [W-1:0] vals [0:(1<<16)-1];
    integer n, gap, stall, seed, fout, ip, ipn, nout;
    reg [8*256-1:0] in_file, out_file;

    reg          in_valid;
    wire         in_ready, out_valid;
    reg          out_ready;
    wire [7:0]   code;
    wire [15:0]  tag;

    rt_srgb #(.EXP_W(EXP_W), .MAN_W(MAN_W), .FRAC(SRGB_FRAC), .BINADES(SRGB_BINADES),
              .TABLE(SRGB_TABLE), .TAG_W(16)) dut (
        .clk(clk), .rst(rst), .in_valid_i(in_valid), .in_ready_o(in_ready),
        .in_y_i(vals[ip]), .in_tag_i(ip[15:0]), .out_valid_o(out_valid),
        .out_ready_i(out_ready), .out_code_o(code), .out_tag_o(tag)
    );

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "need +n");
        if (!$value$plusargs("gap=%d", gap)) gap = 0;
        if (!$value$plusargs("stall=%d", stall)) stall = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        $readmemh(in_file, vals, 0, n - 1);
        fout = $fopen(out_file, "w");
        void'($urandom(seed));
        ip = 0; nout = 0; in_valid = 0; out_ready = 0;
        repeat (3) @(posedge clk);
        rst <= 0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            if (out_valid && out_ready) begin
                $fwrite(fout, "%04x %02x\n", tag, code);
                nout = nout + 1;
                if (nout == n) begin
                    $fclose(fout);
                    $finish;
                end
            end
            ipn = ip + ((in_valid && in_ready) ? 1 : 0);
            ip <= ipn;
            // valid held until taken; a new one after a random gap
            if (!(in_valid && !in_ready))
                in_valid <= (ipn < n) && (($urandom % 100) >= gap);
            out_ready <= ($urandom % 100) >= stall;
        end
    end
endmodule
