// Testbench for fp_div_pipe at one format and ROWS.
//
// Operations come from +in (one 64-bit hex word per line: a in bits 63..32, b in bits 31..0,
// each float in the low W bits of its field); results go to +out (one 48-bit hex word per
// line: tag in bits 47..32, y in bits 31..0), then a line "cycles C" with the cycles from the
// first accepted operation to the last result. The tag of operation i is i mod 2^16, so the
// Python side checks order and the tag path. The source inserts random idle cycles (+idle
// percent), the sink random backpressure (+bp percent), seeded by +seed. The stream protocol
// is checked on the way: a result that is valid and not taken must stay valid and unchanged.
`timescale 1ns/1ps
module tb_fp_div_pipe;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ROWS = 1;
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer TW = 16;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg  [63:0] vec [0:(1<<18)-1];
    integer n_ops, seed, idle_pct, bp_pct, fout, sent, got;
    reg [8*256-1:0] in_file, out_file;
    longint cycles = 0, t_first = -1;

    reg           src_valid;
    reg  [63:0]   src_word;
    reg  [TW-1:0] src_tag;
    reg           snk_ready;
    wire          in_ready, out_valid;
    wire [W-1:0]  y;
    wire [TW-1:0] tag;
    reg           held_q;
    reg  [W-1:0]  held_y;
    reg  [TW-1:0] held_tag;

    fp_div_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ROWS(ROWS), .TAG_W(TW)) dut (
        .clk(clk), .rst(rst), .in_valid_i(src_valid), .in_ready_o(in_ready),
        .a_i(src_word[32 +: W]), .b_i(src_word[0 +: W]), .tag_i(src_tag),
        .out_valid_o(out_valid), .out_ready_i(snk_ready), .y_o(y), .tag_o(tag));

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_ops)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        $readmemh(in_file, vec, 0, n_ops - 1);
        fout = $fopen(out_file, "w");
        src_valid = 0; snk_ready = 0; sent = 0; got = 0; held_q = 0;
        void'($urandom(seed));
        repeat (3) @(posedge clk);
        rst = 0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            cycles <= cycles + 1;
            // source: a new operation when the previous one is taken (or none is offered)
            if (src_valid && in_ready) begin
                if (t_first < 0) t_first = cycles;
                sent = sent + 1;
            end
            if ((!src_valid || in_ready)) begin
                if (sent < n_ops && ($urandom % 100) >= idle_pct) begin
                    src_valid <= 1;
                    src_word  <= vec[sent];
                    src_tag   <= sent[TW-1:0];
                end else begin
                    src_valid <= 0;
                end
            end
            // protocol: a stalled result stays valid and unchanged
            if (held_q && (!out_valid || y != held_y || tag != held_tag))
                $fatal(1, "result changed while stalled");
            held_q   <= out_valid && !snk_ready;
            held_y   <= y;
            held_tag <= tag;
            if (out_valid && snk_ready) begin
                $fwrite(fout, "%04x%08x\n", tag, {{(32-W){1'b0}}, y});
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
