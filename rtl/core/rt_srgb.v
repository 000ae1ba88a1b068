`default_nettype none
// rt_srgb: the frame unit's sRGB table (docs/frame.md "sRGB table"): a clamped linear value
// (FINISH's y, a float of the device format in [+0, 1]) -> its 8-bit sRGB code.
//
//   e = the biased exponent of y, b = e - (BIAS - BINADES)
//   sign set, e = 0 or b < 0   -> 0          (zeros, negatives, values below 2^-BINADES)
//   b >= BINADES               -> 255        (1 and above, inf, NaN patterns)
//   else                       -> TABLE[b << FRAC | the top FRAC fraction bits]
//
// bit for bit rtunit.model.srgb.lookup. TABLE is GENERATED (rtunit.model.srgb.table(), by
// `python -m rtunit.model.srgb --vh build/gen/rt_srgb_rom.vh`): the instantiator includes that
// header and passes SRGB_TABLE, SRGB_FRAC and SRGB_BINADES, so this file needs no generated
// file itself. The table is read synchronously (a block RAM with a clock enable: 2048 x 8
// bits is one ECP5 DP16KD, 4 iCE40 EBR).
//
// Drive: a one-entry pipeline stage with valid/ready: in_* is taken when in_ready_o (the
// stage is empty or its value leaves in that cycle); the code comes out a cycle later on
// out_* with the value's tag and stays until out_ready_i.
module rt_srgb #(
    parameter integer EXP_W   = 8,     // float exponent bits (5..11)
    parameter integer MAN_W   = 23,    // float fraction bits (>= FRAC)
    parameter integer FRAC    = 7,     // SRGB_FRAC: fraction bits indexing the table
    parameter integer BINADES = 16,    // SRGB_BINADES: binades below 1 in the table
    parameter [8*(BINADES<<FRAC)-1:0] TABLE = {8*(BINADES<<FRAC){1'b0}},  // entry 0 low
    parameter integer TAG_W   = 1      // tag bits carried with a value
) (
    input  wire                 clk,
    input  wire                 rst,
    input  wire                 in_valid_i,
    output wire                 in_ready_o,
    input  wire [EXP_W+MAN_W:0] in_y_i,
    input  wire [TAG_W-1:0]     in_tag_i,
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [7:0]           out_code_o,
    output wire [TAG_W-1:0]     out_tag_o
);
    localparam integer W     = 1 + EXP_W + MAN_W;
    localparam integer BIAS  = (1 << (EXP_W - 1)) - 1;
    localparam integer N     = BINADES << FRAC;
    localparam integer BW    = $clog2(BINADES);
    localparam integer SW    = EXP_W + 2;                 // signed exponent arithmetic
    localparam integer LOW   = BIAS - BINADES;            // exponent of table entry 0
    localparam [31:0]   LOW32  = LOW;                     // two's complement
    localparam [31:0]   BIN32  = BINADES;
    localparam [SW-1:0] LOW_S  = LOW32[SW-1:0];
    localparam [SW-1:0] BIN_S  = BIN32[SW-1:0];

    generate
        if (EXP_W < 5 || EXP_W > 11 || MAN_W < FRAC || FRAC < 1 || BINADES < 2 ||
            (1 << BW) != BINADES || TAG_W < 1) begin : g_bad
            rtunit_param_error_rt_srgb u_err ();
        end
    endgenerate

    reg [7:0] rom [0:N-1];
    integer k;
    initial begin
        for (k = 0; k < N; k = k + 1)
            rom[k] = TABLE[8*k +: 8];
    end

    wire [EXP_W-1:0] e    = in_y_i[W-2:MAN_W];
    wire [FRAC-1:0]  top  = in_y_i[MAN_W-1 -: FRAC];
    wire [SW-1:0]    b    = {2'b00, e} - LOW_S;          // two's complement
    wire             b_lo = b[SW-1];                      // b < 0
    wire             b_hi = !b[SW-1] && (b >= BIN_S);     // b >= BINADES
    wire             zero = in_y_i[W-1] || (e == {EXP_W{1'b0}}) || b_lo;
    wire [BW+FRAC-1:0] idx = {b[BW-1:0], top};

    reg             full_q;
    reg [7:0]       rom_q;
    reg             zero_q, one_q;
    reg [TAG_W-1:0] tag_q;
    wire            take = in_valid_i && in_ready_o;

    assign in_ready_o  = !full_q || out_ready_i;
    assign out_valid_o = full_q;
    assign out_code_o  = zero_q ? 8'd0 : one_q ? 8'd255 : rom_q;
    assign out_tag_o   = tag_q;

    always @(posedge clk) begin
        if (take)
            rom_q <= rom[idx];
    end

    always @(posedge clk) begin
        if (rst) begin
            full_q <= 1'b0;
            zero_q <= 1'b0;
            one_q  <= 1'b0;
            tag_q  <= {TAG_W{1'b0}};
        end else begin
            if (take) begin
                full_q <= 1'b1;
                zero_q <= zero;
                one_q  <= b_hi;
                tag_q  <= in_tag_i;
            end else if (out_ready_i) begin
                full_q <= 1'b0;
            end
        end
    end
endmodule
`default_nettype wire
