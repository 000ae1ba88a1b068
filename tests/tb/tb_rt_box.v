// Testbench for rt_box: one vector per line of +in (640 bits, LSB first: o_x o_y o_z inv_x
// inv_y inv_z tmin tbest, then the 12 bound words; each a 32-bit word with the float in its
// low W bits). The 12 words stream in with random gaps (+idle percent); the result is taken
// with random delay (+bp percent). One line per vector to +out: {hit1, hit0, tn1, tn0}
// (tn as 32-bit words).
`timescale 1ns/1ps
module tb_rt_box;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    localparam integer W = 1 + EXP_W + MAN_W;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [639:0] vec [0:(1<<17)-1];
    integer n, seed, idle_pct, bp_pct, fout, i, k, got;
    reg [8*256-1:0] in_file, out_file;

    reg  [W-1:0] ox, oy, oz, ix, iy, iz, tmin, tbest, word;
    reg          word_valid, res_ready;
    wire         word_ready, res_valid, hit0, hit1;
    wire [W-1:0] tn0, tn1;
    wire [31:0]  tn0_32 = tn0;   // zero-extended
    wire [31:0]  tn1_32 = tn1;

    rt_box #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES)) dut (
        .clk(clk), .rst(rst),
        .o_x_i(ox), .o_y_i(oy), .o_z_i(oz), .inv_x_i(ix), .inv_y_i(iy), .inv_z_i(iz),
        .tmin_i(tmin), .tbest_i(tbest),
        .word_valid_i(word_valid), .word_ready_o(word_ready), .word_i(word),
        .res_valid_o(res_valid), .res_ready_i(res_ready),
        .hit0_o(hit0), .hit1_o(hit1), .tn0_o(tn0), .tn1_o(tn1)
    );

    function [W-1:0] wd;
        input [639:0] v;
        input integer idx;
        wd = v[32*idx +: W];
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
            ix = wd(vec[i], 3); iy = wd(vec[i], 4); iz = wd(vec[i], 5);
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
                    $fwrite(fout, "%x\n", {hit1, hit0, tn1_32, tn0_32});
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
