`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// rt_ray_check: the ray-validity test of both cores on the components of a ray record.
//
// bad_o = an origin or direction component is NaN or infinite (exponent field all ones), or
// the direction is zero (every exponent field zero: DAZ reads subnormals as zero). The third
// condition of an invalid ray, !(tmin <= tmax), needs an fp_cmp, which each core places
// where it has one (rt_core shares its stack comparator, rt_setup has its own). A ray found
// bad is a miss flagged HIT_FLAG_INVALID, no node visited (golden.ray_invalid).
//
// Drive: ray_i is a ray record (fw/protocol.toml [ray]: field f at bits 8*RAY_OFF_F and up,
// the float in its low EXP_W+MAN_W+1 bits); no clock.
module rt_ray_check #(
    parameter integer EXP_W = 8,   // float exponent bits
    parameter integer MAN_W = 23   // float fraction bits
) (
    input  wire [`RT_RAY_W-1:0] ray_i,
    output wire                 bad_o
);
    `include "rt_protocol.vh"

    localparam integer W = 1 + EXP_W + MAN_W;

    generate
        if (W > 32) begin : g_bad_fmt
            rtunit_param_error_rt_ray_check_float_wider_than_32 u_err();
        end
    endgenerate

    // the exponent field of the float field at byte offset off
    function [EXP_W-1:0] expo;
        input integer off;
        expo = ray_i[8*off + MAN_W +: EXP_W];
    endfunction
    wire [6*EXP_W-1:0] e = {expo(RAY_OFF_OX), expo(RAY_OFF_OY), expo(RAY_OFF_OZ),
                            expo(RAY_OFF_DX), expo(RAY_OFF_DY), expo(RAY_OFF_DZ)};
    wire [5:0]         nonfinite;
    genvar k;
    generate
        for (k = 0; k < 6; k = k + 1) begin : g_comp
            assign nonfinite[k] = &e[EXP_W*k +: EXP_W];
        end
    endgenerate
    // the direction's fields are the low three
    assign bad_o = (|nonfinite) || ~|e[0 +: 3*EXP_W];

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, ray_i};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
