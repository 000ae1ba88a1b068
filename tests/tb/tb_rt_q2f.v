// Testbench for rt_q2f (combinational): one vector per line of +in, {header[31:0], q[15:0]}
// (48 bits); one result per line to +out (the 32-bit float).
`timescale 1ns/1ps
module tb_rt_q2f;
    reg  [47:0] vec [0:(1<<16)-1];
    reg  [31:0] header;
    reg  [15:0] q;
    wire [31:0] y;
    integer n, i, fout;
    reg [8*256-1:0] in_file, out_file;

    rt_q2f #(.EXP_W(8), .MAN_W(23), .Q_W(16)) dut (.header_i(header), .q_i(q), .y_o(y));

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "+in missing");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "+out missing");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "+n missing");
        $readmemh(in_file, vec, 0, n - 1);
        fout = $fopen(out_file, "w");
        for (i = 0; i < n; i = i + 1) begin
            {header, q} = vec[i];
            #1;
            $fwrite(fout, "%x\n", y);
        end
        $fclose(fout);
        $finish;
    end
endmodule
