`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// frame_crc: combinational one-byte update of the protocol's frame CRC, as fw/protocol.toml
// defines it (PROTO_CRC_*, POLY by default: CRC-32/ISO-HDLC, the reflected polynomial 0xEDB88320, bits taken
// least significant first, init and final xor 0xFFFFFFFF; zlib's crc32).
//
// Drive crc_i with the running register (PROTO_CRC_INIT before the first byte) and byte_i with
// the next byte; crc_o is the register after that byte. The CRC of the bytes so far is
// crc_o ^ PROTO_CRC_XOROUT, sent least significant byte first. Pure logic, no clock. Used by
// frame_rx and frame_tx (cmd..payload) and cmd_exec (MEMCRC); matches rtunit.protocol.crc32.
module frame_crc #(
    parameter [`RT_CRC_W-1:0] POLY = `RT_CRC_POLY   // reflected polynomial (PROTO_CRC_POLY)
) (
    input  wire [`RT_CRC_W-1:0] crc_i,   // running register before byte_i
    input  wire [7:0]     byte_i,  // next data byte
    output reg  [`RT_CRC_W-1:0] crc_o    // running register after byte_i
);
    // verilator lint_off UNUSEDPARAM
    // (the shared protocol header defines every protocol constant; each module uses a few)
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
    // verilator lint_on UNUSEDPARAM

    generate
        if (PROTO_CRC_BYTES != 4) begin : g_bad_width
            rtunit_param_error_frame_crc_bytes u_err ();   // the update below is for 32 bits
        end
    endgenerate

    integer i;
    always @* begin
        crc_o = crc_i ^ {{(`RT_CRC_W - 8){1'b0}}, byte_i};
        for (i = 0; i < 8; i = i + 1)
            crc_o = crc_o[0] ? ((crc_o >> 1) ^ POLY) : (crc_o >> 1);
    end
endmodule
`default_nettype wire
