// Testbench for frame_crc: +in holds one 9-bit hex word per line, {restart, byte}; restart = 1
// starts a new message from PROTO_CRC_INIT. For every byte the CRC of the message so far (the
// register after it, final xor applied) goes to +out (8 hex digits a line).
`timescale 1ns/1ps
module tb_frame_crc;
`include "rt_protocol.vh"
    reg  [8:0]  items [0:(1<<16)-1];
    integer     n_items, fout, i;
    reg [8*256-1:0] in_file, out_file;
    reg  [31:0] crc;
    reg  [7:0]  b;
    wire [31:0] crc_next;

    frame_crc dut (.crc_i(crc), .byte_i(b), .crc_o(crc_next));

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_items)) $fatal(1, "need +n");
        $readmemh(in_file, items, 0, n_items - 1);
        fout = $fopen(out_file, "w");
        crc = PROTO_CRC_INIT;
        for (i = 0; i < n_items; i = i + 1) begin
            if (items[i][8]) crc = PROTO_CRC_INIT;
            b = items[i][7:0];
            #1;
            $fwrite(fout, "%08x\n", crc_next ^ PROTO_CRC_XOROUT);
            crc = crc_next;
        end
        $fclose(fout);
        $finish;
    end
endmodule
