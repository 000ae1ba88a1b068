`default_nettype none
// crc16: combinational one-byte update of CRC-16/CCITT-FALSE (poly 0x1021, MSB first, no
// reflection, no final xor; the init value 0xFFFF is applied by the user at frame start).
//
// Drive crc_i with the running value (16'hFFFF before the first byte) and byte_i with the next
// byte; crc_o is the running value after that byte. Pure logic, no clock. Matches
// rtunit.protocol.crc16 byte for byte.
module crc16 #(
    parameter [15:0] POLY = 16'h1021   // generator polynomial (x^16 implicit)
) (
    input  wire [15:0] crc_i,   // running CRC before byte_i
    input  wire [7:0]  byte_i,  // next data byte
    output reg  [15:0] crc_o    // running CRC after byte_i
);
    integer i;
    always @* begin
        crc_o = crc_i ^ {byte_i, 8'h00};
        for (i = 0; i < 8; i = i + 1)
            crc_o = crc_o[15] ? ({crc_o[14:0], 1'b0} ^ POLY) : {crc_o[14:0], 1'b0};
    end
endmodule
`default_nettype wire
