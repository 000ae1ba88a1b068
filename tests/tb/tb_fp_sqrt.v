// Testbench for fp_sqrt at one format.
//
// Operands come from +in (one 32-bit hex word per line, the float in the low W bits), the
// results go to +out (one 48-bit hex word per line: bits 47..32 = tag, bits 31..0 = y),
// followed by a line "cycles C" with the number of cycles from the first accepted operation
// to the last result. The tag of operation i is i mod 2^16, so the Python side checks order
// and the tag path. The source idles at random (+idle percent), the sink applies random
// backpressure (+bp percent), seeded by +seed; a result that is valid and not taken must
// stay valid and unchanged until it is taken.
`timescale 1ns/1ps
module tb_fp_sqrt;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer TW = 16;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg  [31:0] vec [0:(1<<18)-1];
    integer n_ops, seed, idle_pct, bp_pct, fout, sent, got;
    reg [8*256-1:0] in_file, out_file;
    longint cycles = 0, t_first = -1, stall = 0;

    reg           src_valid;
    reg  [31:0]   src_word;
    reg  [TW-1:0] src_tag;
    reg           snk_ready;
    wire          in_ready, out_valid;
    wire [W-1:0]  y;
    wire [TW-1:0] y_tag;

    fp_sqrt #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TW)) dut (
        .clk(clk), .rst(rst), .in_valid_i(src_valid), .in_ready_o(in_ready),
        .a_i(src_word[W-1:0]), .tag_i(src_tag),
        .out_valid_o(out_valid), .out_ready_i(snk_ready), .y_o(y), .tag_o(y_tag));

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_ops)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        $readmemh(in_file, vec, 0, n_ops - 1);
        fout = $fopen(out_file, "w");
        src_valid = 0; src_word = 0; src_tag = 0; snk_ready = 0;
        sent = 0; got = 0;
        void'($urandom(seed));
        repeat (4) @(posedge clk);
        rst = 0;
    end

    // operation source (valid never depends on ready; data held until the transfer)
    always @(posedge clk) begin
        cycles <= cycles + 1;
        if (!rst) begin
            if (src_valid && in_ready) begin
                if (t_first < 0) t_first = cycles;
                sent = sent + 1;
                src_valid <= 0;
            end
            if ((!src_valid || in_ready) && sent < n_ops && ($urandom % 100) >= idle_pct) begin
                src_valid <= 1;
                src_word <= vec[sent];
                src_tag <= sent[TW-1:0];
            end
            snk_ready <= ($urandom % 100) >= bp_pct;
        end
    end

    // result sink and stream-protocol check
    reg          held_valid = 0;
    reg [47:0]   held_word;
    wire [47:0]  out_word = {y_tag, {(32-W){1'b0}}, y};
    always @(posedge clk) begin
        if (!rst) begin
            if (held_valid && !(out_valid && out_word == held_word))
                $fatal(1, "result %0d dropped or changed while stalled", got);
            held_valid <= out_valid && !snk_ready;
            held_word <= out_word;
            if (out_valid && snk_ready) begin
                $fwrite(fout, "%012x\n", out_word);
                got = got + 1;
                stall = 0;
                if (got == n_ops) begin
                    $fwrite(fout, "cycles %0d\n", cycles - t_first);
                    $fclose(fout);
                    $finish;
                end
            end else begin
                stall = stall + 1;
                if (stall > 100000) $fatal(1, "no result for 100000 cycles (got %0d)", got);
            end
        end
    end
endmodule
