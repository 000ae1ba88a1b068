`default_nettype none
// $_TBUF_: Yosys's internal tristate buffer, for post-synthesis simulation only.
//
// synth_ecp5 leaves the board top's bidirectional SDRAM data pins (boards/ulx3s_top.v:
// sdram_d = oe ? dout : 'z) as this generic cell, which nextpnr turns into the I/O buffer's
// tristate control; Yosys's share/ecp5 models do not include it. Y follows A while E is
// high and floats otherwise.
module \$_TBUF_ (
    input  wire A,
    input  wire E,
    output wire Y
);
    assign Y = E ? A : 1'bz;
endmodule
`default_nettype wire
