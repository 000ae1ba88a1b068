`default_nettype none
// rt_rec_div: a word address of the packed scene layout split into record index and word
// offset, combinationally: rec_o = floor(addr_i / D), word_o = addr_i - rec_o * D.
//
// The division by the constant D is a multiplication by M = ceil(2^S / D) and a shift by
// S = AW + ceil(log2 D), exact for every AW-bit address (the error M*D - 2^S < D <= 2^(S-AW)).
// Used by the record memories (rt_rec_cache, rt_rec_words) to map the packed word addresses
// of the upload and of rt_core onto records. Drive: a pure function of addr_i, no clock.
module rt_rec_div #(
    parameter integer D  = 14,   // words per record (>= 1)
    parameter integer AW = 24    // address bits (1..32)
) (
    input  wire [AW-1:0] addr_i,
    output wire [AW-1:0] rec_o,
    output wire [4:0]    word_o  // addr_i mod D (D <= 32)
);
    localparam integer LD = $clog2(D);
    localparam integer S  = AW + LD;
    localparam [63:0]  D64 = {32'd0, D};
    localparam [63:0]  M  = ((64'd1 << S) + D64 - 64'd1) / D64;

    generate
        if (D < 1 || D > 32 || AW < 1 || AW > 32) begin : g_bad
            rtunit_param_error_rt_rec_div_params u_err ();
        end
    endgenerate

    wire [63:0] prod = {{(64-AW){1'b0}}, addr_i} * M;
    wire [63:0] q    = prod >> S;
    wire [63:0] back = q * D64;
    wire [63:0] rem  = {{(64-AW){1'b0}}, addr_i} - back;
    assign rec_o  = q[AW-1:0];
    assign word_o = rem[4:0];

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, q[63:AW], rem[63:5]};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
