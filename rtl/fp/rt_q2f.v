`default_nettype none
// rt_q2f - exact dequantization of a quantized box bound: y = (m + q) * 2^s as a float.
//
// Quantized scenes (precision "q16", docs/architecture.md "Quantized boxes") store every
// child-box bound as an unsigned Q_W-bit grid index q on a per-axis power-of-two grid whose
// origin m (a signed grid index) and step exponent come from the scene header word
// (|m + q| < 2^24 always, so the integer has at most 24 bits):
//   header[31:24]  biased exponent field E of the grid step 2^s (E = s + bias, so a bound
//                  (m + q) * 2^s whose integer n = m + q has its leading one at bit L gets the
//                  exponent field E + L)
//   header[23:0]   m, two's complement
// The builder picks the grid so that |n| < 2^(MAN_W+1) and E + L stays inside the normal
// range, so the conversion is exact: no rounding, no overflow, and the box the core tests is
// exactly the box the host rounded outward onto the grid. n = 0 gives +0.
//
// Driving it: purely combinational (a 25-bit add, a leading-one detector and a shifter).
module rt_q2f #(
    parameter integer EXP_W = 8,   // float exponent bits
    parameter integer MAN_W = 23,  // float fraction bits (MAN_W + 1 >= 24: n has 24 bits + sign)
    parameter integer Q_W   = 16   // grid index bits
) (
    input  wire [31:0]          header_i,  // {E[7:0], m[23:0]}
    input  wire [Q_W-1:0]       q_i,       // grid index
    output reg  [EXP_W+MAN_W:0] y_o        // sign | exponent | fraction
);
    localparam integer NW = 26;            // n = m + q: 24-bit signed + 16-bit unsigned
    localparam integer LW = 5;             // leading-one position 0..23

    generate
        if (MAN_W < 23 || EXP_W != 8) begin : g_bad_fmt
            rtunit_param_error_rt_q2f_needs_fp32 u_err();
        end
        if (Q_W < 1 || Q_W > 16) begin : g_bad_q
            rtunit_param_error_rt_q2f_q_width u_err();
        end
    endgenerate

    wire signed [NW-1:0] m = {{(NW-24){header_i[23]}}, header_i[23:0]};
    wire signed [NW-1:0] n = m + $signed({{(NW-Q_W){1'b0}}, q_i});
    wire                 neg = n[NW-1];
    wire [NW-1:0]        mag = neg ? (~n + {{(NW-1){1'b0}}, 1'b1}) : n;
    // |n| < 2^24 by construction (the builder's grid choice): bits 25..24 are always zero.
    wire [MAN_W:0]       mag_lo = {{(MAN_W+1-24){1'b0}}, mag[23:0]};
    // verilator lint_off UNUSEDSIGNAL
    wire                 unused_mag = &{1'b0, mag[NW-1:24]};
    // verilator lint_on UNUSEDSIGNAL

    reg [LW-1:0]    lead;
    // verilator lint_off UNUSEDSIGNAL
    reg [MAN_W:0]   sig;                   // normalized significand, leading one at MAN_W
    // verilator lint_on UNUSEDSIGNAL
    integer i;
    always @* begin
        lead = {LW{1'b0}};
        for (i = 0; i < 24; i = i + 1) begin
            if (mag[i]) lead = i[LW-1:0];
        end
        sig = mag_lo << (MAN_W[LW:0] - {1'b0, lead});
        if (mag_lo == {(MAN_W+1){1'b0}}) begin
            y_o = {(EXP_W+MAN_W+1){1'b0}};
        end else begin
            y_o = {neg, header_i[31:24] + {3'b000, lead}, sig[MAN_W-1:0]};
        end
    end
endmodule
`default_nettype wire
