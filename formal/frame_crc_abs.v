`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// frame_crc, abstracted for formal/frame_rx.sby: the same ports, a cheap byte-step function
// (rotate by a byte, xor the byte in) in place of CRC-32. frame_rx's proof is about framing:
// which bytes go into the CRC, which bytes it is compared with, and what the parser does with
// the verdict. Those properties compare frame_rx's CRC register with a shadow that steps
// through the same module, so they hold whatever the step function is; a 32-bit XOR network
// only makes z3's unrolling slow. The real function is checked against zlib's crc32 byte for
// byte by simulation (tests/rtl/test_frontend.py::test_frame_crc_matches_protocol).
module frame_crc (
    input  wire [`RT_CRC_W-1:0] crc_i,
    input  wire [7:0]           byte_i,
    output wire [`RT_CRC_W-1:0] crc_o
);
    assign crc_o = {crc_i[`RT_CRC_W-9:0], crc_i[`RT_CRC_W-1 -: 8] ^ byte_i};
endmodule
`default_nettype wire
