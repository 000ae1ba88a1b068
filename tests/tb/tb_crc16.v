// Testbench for crc16: +in holds one 9-bit hex word per line, {restart, byte}; restart = 1
// starts a new message from 16'hFFFF. For every byte the running CRC after it goes to +out
// (4 hex digits a line).
`timescale 1ns/1ps
module tb_crc16;
    reg  [8:0]  items [0:(1<<16)-1];
    integer     n_items, fout, i;
    reg [8*256-1:0] in_file, out_file;
    reg  [15:0] crc;
    reg  [7:0]  b;
    wire [15:0] crc_next;

    crc16 dut (.crc_i(crc), .byte_i(b), .crc_o(crc_next));

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_items)) $fatal(1, "need +n");
        $readmemh(in_file, items, 0, n_items - 1);
        fout = $fopen(out_file, "w");
        crc = 16'hFFFF;
        for (i = 0; i < n_items; i = i + 1) begin
            if (items[i][8]) crc = 16'hFFFF;
            b = items[i][7:0];
            #1;
            $fwrite(fout, "%04x\n", crc_next);
            crc = crc_next;
        end
        $fclose(fout);
        $finish;
    end
endmodule
