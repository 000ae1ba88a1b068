// Testbench for the floating-point units (fp_add, fp_mul, fp_div, fp_cmp, fp_sqrt) at one format.
//
// All five units are instantiated; +unit=0..4 (add, mul, div, cmp, sqrt; fp_sqrt takes a
// only) picks the one that gets the
// stream. Operations come from +in (one 80-bit hex word per line: bit 64 = subtract (fp_add
// only), bits 63..32 = a, bits 31..0 = b, floats in the low W bits of their field) and the
// results go to +out (one 48-bit hex word per line: bits 47..32 = tag, bits 31..0 = y, or for
// fp_cmp {unord, eq, lt} in bits 2..0), followed by a line "cycles C" with the number of
// cycles from the first accepted operation to the last result. The tag of operation i is
// i mod 2^16, so the Python side checks order and the tag path too.
//
// The source inserts random idle cycles (+idle percent), the sink random backpressure (+bp
// percent), seeded by +seed. The stream protocol of the unit is checked on the way: a result
// that is valid and not taken must stay valid and unchanged until it is taken. fp_cmp is
// combinational and is wrapped as a pass-through stream (valid in = valid out).
`timescale 1ns/1ps
module tb_fp;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer DIV_BITS = 1;     // fp_div quotient bits per cycle
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer TW = 16;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg  [79:0] vec [0:(1<<18)-1];
    integer n_ops, seed, idle_pct, bp_pct, unit, fout, sent, got;
    reg [8*256-1:0] in_file, out_file;
    longint cycles = 0, t_first = -1, stall = 0;

    reg           src_valid;
    reg  [79:0]   src_word;
    reg  [TW-1:0] src_tag;
    reg           snk_ready;
    wire [W-1:0]  op_a = src_word[32 +: W];
    wire [W-1:0]  op_b = src_word[0 +: W];
    wire          op_sub = src_word[64];

    wire [4:0]    u_in_ready, u_out_valid;
    wire [W-1:0]  y_add, y_mul, y_div, y_sqrt;
    wire [TW-1:0] t_add, t_mul, t_div, t_sqrt;
    wire          c_lt, c_eq, c_un;

    fp_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES), .TAG_W(TW)) u_add (
        .clk(clk), .rst(rst), .in_valid_i(src_valid && unit == 0), .in_ready_o(u_in_ready[0]),
        .a_i(op_a), .b_i(op_b), .sub_i(op_sub), .tag_i(src_tag),
        .out_valid_o(u_out_valid[0]), .out_ready_i(snk_ready), .y_o(y_add), .tag_o(t_add));
    fp_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES), .TAG_W(TW)) u_mul (
        .clk(clk), .rst(rst), .in_valid_i(src_valid && unit == 1), .in_ready_o(u_in_ready[1]),
        .a_i(op_a), .b_i(op_b), .tag_i(src_tag),
        .out_valid_o(u_out_valid[1]), .out_ready_i(snk_ready), .y_o(y_mul), .tag_o(t_mul));
    fp_div #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TW), .BITS(DIV_BITS)) u_div (
        .clk(clk), .rst(rst), .in_valid_i(src_valid && unit == 2), .in_ready_o(u_in_ready[2]),
        .a_i(op_a), .b_i(op_b), .tag_i(src_tag),
        .out_valid_o(u_out_valid[2]), .out_ready_i(snk_ready), .y_o(y_div), .tag_o(t_div));
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp (
        .a_i(op_a), .b_i(op_b), .lt_o(c_lt), .eq_o(c_eq), .unord_o(c_un));
    fp_sqrt #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TW)) u_sqrt (
        .clk(clk), .rst(rst), .in_valid_i(src_valid && unit == 4), .in_ready_o(u_in_ready[4]),
        .a_i(op_a), .tag_i(src_tag),
        .out_valid_o(u_out_valid[4]), .out_ready_i(snk_ready), .y_o(y_sqrt), .tag_o(t_sqrt));
    assign u_in_ready[3]  = snk_ready;
    assign u_out_valid[3] = src_valid && unit == 3;

    wire          in_ready  = u_in_ready[unit];
    wire          out_valid = u_out_valid[unit];
    wire [31:0]   out_y     = (unit == 0) ? {{(32-W){1'b0}}, y_add} :
                              (unit == 1) ? {{(32-W){1'b0}}, y_mul} :
                              (unit == 2) ? {{(32-W){1'b0}}, y_div} :
                              (unit == 4) ? {{(32-W){1'b0}}, y_sqrt} :
                                            {29'd0, c_un, c_eq, c_lt};
    wire [TW-1:0] out_tag   = (unit == 0) ? t_add : (unit == 1) ? t_mul :
                              (unit == 2) ? t_div : (unit == 4) ? t_sqrt : src_tag;

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_ops)) $fatal(1, "need +n");
        if (!$value$plusargs("unit=%d", unit)) $fatal(1, "need +unit");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (unit < 0 || unit > 4) $fatal(1, "unit must be 0..4");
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
    always @(posedge clk) begin
        if (!rst) begin
            if (held_valid && !(out_valid && {out_tag, out_y} == held_word))
                $fatal(1, "result %0d dropped or changed while stalled", got);
            held_valid <= out_valid && !snk_ready;
            held_word <= {out_tag, out_y};
            if (out_valid && snk_ready) begin
                $fwrite(fout, "%012x\n", {out_tag, out_y});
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
