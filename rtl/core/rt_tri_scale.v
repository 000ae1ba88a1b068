`default_nettype none
// rt_tri_scale: the last two layers of both pipelined triangle tests (rt_tri_pipe,
// rt_tri_wt_pipe): 1/det, then the three numerators times 1/det.
//
// Takes det, three numerators (the unit's t, u, v before the division, in the lanes it wants
// them back), an ok bit and side data riding along; returns y[k] = num[k] * (1/det) and
// ok_o = ok_i && det != 0 && det not NaN && 1/det != 0 (fp_cmp; 1/det is flushed to zero when
// |det| is beyond the format's range, and t = u = v = 0 would then pass every test), exactly as
// golden._tri_test and golden._tri_test_wt. Layers: fp_div_pipe (ONE / det, DIV_ROWS rows per
// stage), then an fp_lanes group of three multipliers (MUL_STAGES, FOLD as the unit's other
// layers); the numerators, ok and the side data ride in the divider's tag and the group's side.
//
// Drive: a valid/ready stream in and out, as fp_lanes: the transfer is on a rising edge with
// valid and ready high; in_ready_o depends combinationally on out_ready_i.
module rt_tri_scale #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits
    parameter integer MUL_STAGES = 2,   // fp_mul latency
    parameter integer DIV_ROWS   = 1,   // fp_div_pipe rows per stage
    parameter integer FOLD       = 1,   // fp_lanes FOLD of the multiplier group
    parameter integer SIDE_W     = 8    // side data bits
) (
    input  wire                       clk,
    input  wire                       rst,
    input  wire                       in_valid_i,
    output wire                       in_ready_o,
    input  wire [EXP_W+MAN_W:0]       det_i,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] num_i,    // lane k: num_i[W*k +: W]
    input  wire                       ok_i,
    input  wire [SIDE_W-1:0]          side_i,
    output wire                       out_valid_o,
    input  wire                       out_ready_i,
    output wire [3*(EXP_W+MAN_W+1)-1:0] y_o,      // lane k: num[k] * (1/det)
    output wire                       ok_o,
    output wire [SIDE_W-1:0]          side_o
);
    localparam integer W    = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ZERO = {W{1'b0}};
    localparam [W-1:0] ONE  = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    localparam integer DT   = 3 * W + 1 + SIDE_W;    // the divider's tag: num ok side

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(SIDE_W),
               .COUNTS_OK(MUL_STAGES >= 1 && DIV_ROWS >= 1 && FOLD >= 1)) u_check ();

    // det == 0 or NaN
    wire det_zero, det_nan, unused_det_lt;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_det (
        .a_i(det_i), .b_i(ZERO), .lt_o(unused_det_lt), .eq_o(det_zero), .unord_o(det_nan)
    );

    // 1/det
    wire          dv, mr;
    wire [W-1:0]  inv;
    wire [DT-1:0] dt;
    fp_div_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ROWS(DIV_ROWS), .TAG_W(DT)) u_div (
        .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .a_i(ONE), .b_i(det_i), .tag_i({num_i, ok_i && !det_zero && !det_nan, side_i}),
        .out_valid_o(dv), .out_ready_i(mr), .y_o(inv), .tag_o(dt)
    );

    // num * 1/det; ok also needs 1/det not flushed to zero
    wire inv_nz = |inv[W-2:MAN_W];
    fp_lanes #(.OP(1), .LANES(3), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES),
               .FOLD(FOLD), .SIDE_W(1 + SIDE_W)) u_mul (
        .clk(clk), .rst(rst), .in_valid_i(dv), .in_ready_o(mr),
        .a_i(dt[DT-1 -: 3*W]), .b_i({inv, inv, inv}), .sub_i(3'd0),
        .side_i({dt[SIDE_W] & inv_nz, dt[SIDE_W-1:0]}),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i), .y_o(y_o), .side_o({ok_o, side_o})
    );
endmodule
`default_nettype wire
