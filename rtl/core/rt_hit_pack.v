`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// rt_hit_pack: one HIT record (fw/protocol.toml [hit]) from a core's result, both cores.
//
// Each field lands at its header offset (bits 8*HIT_OFF_F and up); t, u, v are zero-extended
// from the device float (EXP_W+MAN_W+1 bits) to their 32-bit fields, flags is HIT_FLAG_HIT,
// _OVERFLOW, _INVALID, _BUDGET from the four flag bits. The core chooses what a miss
// reports (t = +inf, u = v = 0, prim = 0xFFFFFFFF); this module only places the bits.
//
// Drive: combinational, no clock.
module rt_hit_pack #(
    parameter integer EXP_W = 8,   // float exponent bits
    parameter integer MAN_W = 23   // float fraction bits
) (
    input  wire [31:0]                  id_i,
    input  wire [3:0]                   flags_i,  // {budget, invalid, overflow, hit}
    input  wire [3*(EXP_W+MAN_W+1)-1:0] tuv_i,    // {v, u, t}
    input  wire [31:0]                  prim_i,
    input  wire [15:0]                  nodes_i,
    input  wire [15:0]                  tris_i,
    output wire [`RT_HIT_W-1:0]         hit_o
);
    `include "rt_protocol.vh"

    localparam integer W = 1 + EXP_W + MAN_W;

    generate
        if (W > 32 || HIT_BYTES * 8 != `RT_HIT_W) begin : g_bad_w
            rtunit_param_error_rt_hit_pack_widths u_err();
        end
    endgenerate

    // a float in the low W bits of its 32-bit field
    function [31:0] pad32;
        input [W-1:0] x;
        begin
            pad32        = 32'd0;
            pad32[W-1:0] = x;
        end
    endfunction

    assign hit_o[8*HIT_OFF_ID    +: 32] = id_i;
    assign hit_o[8*HIT_OFF_FLAGS +: 8]  = (flags_i[0] ? HIT_FLAG_HIT      : 8'd0)
                                        | (flags_i[1] ? HIT_FLAG_OVERFLOW : 8'd0)
                                        | (flags_i[2] ? HIT_FLAG_INVALID  : 8'd0)
                                        | (flags_i[3] ? HIT_FLAG_BUDGET   : 8'd0);
    assign hit_o[8*HIT_OFF_PRIM  +: 32] = prim_i;
    assign hit_o[8*HIT_OFF_NODES +: 16] = nodes_i;
    assign hit_o[8*HIT_OFF_TRIS  +: 16] = tris_i;

    assign hit_o[8*HIT_OFF_T     +: 32] = pad32(tuv_i[0 +: W]);
    assign hit_o[8*HIT_OFF_U     +: 32] = pad32(tuv_i[W +: W]);
    assign hit_o[8*HIT_OFF_V     +: 32] = pad32(tuv_i[2*W +: W]);
endmodule
`default_nettype wire
