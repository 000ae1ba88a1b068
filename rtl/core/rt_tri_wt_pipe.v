`default_nettype none
// rt_tri_wt_pipe: pipelined watertight ray/triangle test (Woop, Benthin, Wald), one triangle
// per cycle.
//
// Takes a triangle record's three vertices with the ray it is tested against (origin, the
// per-ray shear constants kx ky kz Sx Sy Sz of golden.shear_setup, tmin) and a tag, every
// cycle, and returns t, u, v and hit = ok && tmin <= t, where ok is the sign and determinant
// test: every part of golden.tri_test_wt's hit condition except t < tbest. That last compare
// is the caller's, at retire time and in record order, so the triangles of one leaf can be
// issued back to back while tbest is still being narrowed by the earlier ones (docs/
// architecture.md "Many rays in flight"). Operation for operation as golden._tri_test_wt:
//   L1  A, B, C = p - o in (kx, ky, kz) order                 9 fp_add
//   L2  Sx*Pz, Sy*Pz, Sz*Pz per vertex                        9 fp_mul
//   L3  Px - Sx*Pz, Py - Sy*Pz                                6 fp_add
//   L4  the six edge products                                 6 fp_mul
//   L5  U, V, W; sign test (mixed signs miss)                 3 fp_add
//   L6  U*Az, V*Bz, W*Cz                                      3 fp_mul
//   L7  U + V, U*Az + V*Bz                                    2 fp_add
//   L8  det = (U + V) + W, T = ... + W*Cz; det == 0 or NaN    2 fp_add
//   L9  1/det                                  fp_div_pipe    } rt_tri_scale
//   L10 t = T/det, u = V/det, v = W/det; 1/det != 0  3 fp_mul } (as rt_tri_pipe's L7, L8)
//       tmin <= t
// Latency 5*ADD_STAGES + 4*MUL_STAGES + fp_div_pipe's (DIV_ROWS); each layer is an fp_lanes
// group (lockstep lanes, side data riding along), so the whole unit stalls as one pipeline
// and takes one triangle per cycle while out_ready_i is high; in_ready_o depends
// combinationally on out_ready_i.
// FOLD = F > 1 runs each layer of L lanes on ceil(L / F) operators (fp_lanes folding): one
// triangle per F cycles at most, each layer P - 1 cycles longer (P = its phases), the same
// arithmetic - for a core whose triangle unit is busy a fraction of the time; in_ready_o
// then depends on the first layer's registers only.
//
// Drive: present the record (rec_i[W*k +: W] = record word k: p0.x p0.y p0.z p1.x ...
// p2.z), the ray and the tag with in_valid_i, stable until in_ready_o; take results with
// out_ready_i. t, u, v are defined where the test's ok holds (hit or t out of range).
module rt_tri_wt_pipe #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits
    parameter integer ADD_STAGES = 2,   // fp_add latency
    parameter integer MUL_STAGES = 2,   // fp_mul latency
    parameter integer DIV_ROWS   = 1,   // fp_div_pipe rows per stage
    parameter integer TAG_W      = 8,   // width of the tag carried along
    parameter integer FOLD       = 1    // fp_lanes FOLD: a triangle per FOLD cycles, fewer ops
) (
    input  wire                     clk,
    input  wire                     rst,
    // triangle + ray in
    input  wire                     in_valid_i,
    output wire                     in_ready_o,
    // word k at [k*W +: W]: o.x o.y o.z Sx Sy Sz tmin (rt_tri_pipe's, the shear for d)
    input  wire [7*(EXP_W+MAN_W+1)-1:0] ray_i,
    input  wire [5:0]               k_i,          // {kz, ky, kx}, two bits each
    // the record, word k at [k*W +: W]: p0 p1 p2 n (n unused; rt_tri_pipe's 12 words)
    input  wire [12*(EXP_W+MAN_W+1)-1:0] rec_i,
    input  wire [TAG_W-1:0]         tag_i,
    // result out
    output wire                     out_valid_o,
    input  wire                     out_ready_i,
    // {v, u, t, hit}: hit = ok && tmin <= t (t < tbest not tested)
    output wire [3*(EXP_W+MAN_W+1):0] res_o,
    output wire [TAG_W-1:0]         tag_o
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ZERO = {W{1'b0}};

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W),
               .COUNTS_OK(ADD_STAGES >= 1 && MUL_STAGES >= 1 && DIV_ROWS >= 1 && FOLD >= 1))
        u_check ();

    `include "rt_vec3.vh"
    wire unused_n = &{1'b0, rec_i[9*W +: 3*W]};     // the record's normal: not needed

    // ---------------------------------------------------------------- L1: p - o
    wire [3*W-1:0] org = ray_i[0 +: 3*W];
    wire [1:0]     kx_i = k_i[1:0], ky_i = k_i[3:2], kz_i = k_i[5:4];
    wire [9*W-1:0] l1_a, l1_b;
    genvar j;
    generate
        for (j = 0; j < 3; j = j + 1) begin : g_l1
            wire [3*W-1:0] p = rec_i[3*W*j +: 3*W];
            assign l1_a[W*(3*j)   +: W] = vec3_axis(p, kx_i);
            assign l1_a[W*(3*j+1) +: W] = vec3_axis(p, ky_i);
            assign l1_a[W*(3*j+2) +: W] = vec3_axis(p, kz_i);
            assign l1_b[W*(3*j)   +: W] = vec3_axis(org, kx_i);
            assign l1_b[W*(3*j+1) +: W] = vec3_axis(org, ky_i);
            assign l1_b[W*(3*j+2) +: W] = vec3_axis(org, kz_i);
        end
    endgenerate
    localparam integer S1 = 4 * W + TAG_W;
    wire           v1, r2;
    wire [9*W-1:0] y1;
    wire [S1-1:0]  s1;
    fp_lanes #(.OP(0), .LANES(9), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S1)) u_l1 (
        .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .a_i(l1_a), .b_i(l1_b), .sub_i({9{1'b1}}), .side_i({ray_i[3*W +: W], ray_i[4*W +: W], ray_i[5*W +: W], ray_i[6*W +: W], tag_i}),
        .out_valid_o(v1), .out_ready_i(r2), .y_o(y1), .side_o(s1)
    );
    wire [W-1:0] sx = s1[S1-1 -: W], sy = s1[S1-1-W -: W], sz = s1[S1-1-2*W -: W];
    wire [W+TAG_W-1:0] tmin_tag1 = s1[W+TAG_W-1:0];

    // ---------------------------------------------------------------- L2: S * Pz
    wire [9*W-1:0] l2_a, l2_b;
    wire [6*W-1:0] pxy;                       // px0 py0 px1 py1 px2 py2
    generate
        for (j = 0; j < 3; j = j + 1) begin : g_l2
            wire [W-1:0] pz = y1[W*(3*j+2) +: W];
            assign l2_a[W*(3*j) +: 3*W] = {sz, sy, sx};
            assign l2_b[W*(3*j) +: 3*W] = {pz, pz, pz};
            assign pxy[W*(2*j) +: 2*W]   = y1[W*(3*j) +: 2*W];
        end
    endgenerate
    localparam integer S2 = 6 * W + W + TAG_W;
    wire           v2, r3;
    wire [9*W-1:0] y2;
    wire [S2-1:0]  s2;
    fp_lanes #(.OP(1), .LANES(9), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES),
               .FOLD(FOLD), .SIDE_W(S2)) u_l2 (
        .clk(clk), .rst(rst), .in_valid_i(v1), .in_ready_o(r2),
        .a_i(l2_a), .b_i(l2_b), .sub_i(9'd0), .side_i({pxy, tmin_tag1}),
        .out_valid_o(v2), .out_ready_i(r3), .y_o(y2), .side_o(s2)
    );

    // ---------------------------------------------------------------- L3: shear
    wire [6*W-1:0] l3_b;
    wire [3*W-1:0] zs;                        // Az Bz Cz
    generate
        for (j = 0; j < 3; j = j + 1) begin : g_l3
            assign l3_b[W*(2*j) +: 2*W] = y2[W*(3*j) +: 2*W];   // Sx*Pz, Sy*Pz
            assign zs[W*j +: W]         = y2[W*(3*j+2) +: W];   // Sz*Pz
        end
    endgenerate
    localparam integer S3 = 3 * W + W + TAG_W;
    wire           v3, r4;
    wire [6*W-1:0] y3;
    wire [S3-1:0]  s3;
    fp_lanes #(.OP(0), .LANES(6), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S3)) u_l3 (
        .clk(clk), .rst(rst), .in_valid_i(v2), .in_ready_o(r3),
        .a_i(s2[S2-1 -: 6*W]), .b_i(l3_b), .sub_i({6{1'b1}}), .side_i({zs, s2[W+TAG_W-1:0]}),
        .out_valid_o(v3), .out_ready_i(r4), .y_o(y3), .side_o(s3)
    );

    // ---------------------------------------------------------------- L4: edge products
    wire [W-1:0] ax = y3[0 +: W], ay = y3[W +: W], bx = y3[2*W +: W], by = y3[3*W +: W];
    wire [W-1:0] cx = y3[4*W +: W], cy = y3[5*W +: W];
    wire           v4, r5;
    wire [6*W-1:0] y4;
    wire [S3-1:0]  s4;
    fp_lanes #(.OP(1), .LANES(6), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES),
               .FOLD(FOLD), .SIDE_W(S3)) u_l4 (
        .clk(clk), .rst(rst), .in_valid_i(v3), .in_ready_o(r4),
        .a_i({by, bx, ay, ax, cy, cx}), .b_i({ax, ay, cx, cy, bx, by}), .sub_i(6'd0),
        .side_i(s3), .out_valid_o(v4), .out_ready_i(r5), .y_o(y4), .side_o(s4)
    );

    // ---------------------------------------------------------------- L5: U V W
    wire           v5, r6;
    wire [3*W-1:0] y5;                        // U V W
    wire [S3-1:0]  s5;
    fp_lanes #(.OP(0), .LANES(3), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S3)) u_l5 (
        .clk(clk), .rst(rst), .in_valid_i(v4), .in_ready_o(r5),
        .a_i({y4[4*W +: W], y4[2*W +: W], y4[0 +: W]}),
        .b_i({y4[5*W +: W], y4[3*W +: W], y4[W +: W]}), .sub_i(3'b111),
        .side_i(s4), .out_valid_o(v5), .out_ready_i(r6), .y_o(y5), .side_o(s5)
    );
    // mixed signs miss: (U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0)
    wire [2:0] neg, pos;
    generate
        for (j = 0; j < 3; j = j + 1) begin : g_sign
            wire unused_eq_n, unused_un_n, unused_eq_p, unused_un_p;
            fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_neg (
                .a_i(y5[W*j +: W]), .b_i(ZERO), .lt_o(neg[j]), .eq_o(unused_eq_n),
                .unord_o(unused_un_n));
            fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_pos (
                .a_i(ZERO), .b_i(y5[W*j +: W]), .lt_o(pos[j]), .eq_o(unused_eq_p),
                .unord_o(unused_un_p));
        end
    endgenerate
    wire mixed = (|neg) && (|pos);

    // ---------------------------------------------------------------- L6: U*Az V*Bz W*Cz
    localparam integer S6 = 3 * W + 1 + W + TAG_W;
    wire           v6, r7;
    wire [3*W-1:0] y6;
    wire [S6-1:0]  s6;
    fp_lanes #(.OP(1), .LANES(3), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES),
               .FOLD(FOLD), .SIDE_W(S6)) u_l6 (
        .clk(clk), .rst(rst), .in_valid_i(v5), .in_ready_o(r6),
        .a_i(y5), .b_i(s5[S3-1 -: 3*W]), .sub_i(3'd0),
        .side_i({y5, mixed, s5[W+TAG_W-1:0]}),
        .out_valid_o(v6), .out_ready_i(r7), .y_o(y6), .side_o(s6)
    );
    wire [W-1:0] u6 = s6[S6-1-2*W -: W], v6v = s6[S6-1-W -: W], w6 = s6[S6-1 -: W];

    // ---------------------------------------------------------------- L7, L8: sums
    localparam integer S7 = 3 * W + 1 + W + TAG_W;
    wire           v7, r8;
    wire [2*W-1:0] y7;                        // U + V, U*Az + V*Bz
    wire [S7-1:0]  s7;
    fp_lanes #(.OP(0), .LANES(2), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S7)) u_l7 (
        .clk(clk), .rst(rst), .in_valid_i(v6), .in_ready_o(r7),
        .a_i({y6[0 +: W], u6}), .b_i({y6[W +: W], v6v}), .sub_i(2'b00),
        .side_i({w6, y6[2*W +: W], v6v, s6[W+TAG_W:0]}),
        .out_valid_o(v7), .out_ready_i(r8), .y_o(y7), .side_o(s7)
    );
    localparam integer S8 = 2 * W + 1 + W + TAG_W;
    wire           v8, r9;
    wire [2*W-1:0] y8;                        // det, T
    wire [S8-1:0]  s8;
    fp_lanes #(.OP(0), .LANES(2), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S8)) u_l8 (
        .clk(clk), .rst(rst), .in_valid_i(v7), .in_ready_o(r8),
        .a_i(y7), .b_i({s7[S7-1-W -: W], s7[S7-1 -: W]}), .sub_i(2'b00),
        .side_i({s7[S7-1 -: W], s7[S7-1-2*W -: W], s7[W+TAG_W:0]}),   // W, V, mixed, tmin, tag
        .out_valid_o(v8), .out_ready_i(r9), .y_o(y8), .side_o(s8)
    );

    // ---------------------------------------------------------------- L9, L10: 1/det; t u v
    // (rt_tri_scale: det == 0 or NaN, 1/det != 0; lanes V, W, T -> u, v, t)
    wire [3*W-1:0]     y10;
    wire               ok10;
    wire [W+TAG_W-1:0] s10;                  // tmin, tag
    rt_tri_scale #(.EXP_W(EXP_W), .MAN_W(MAN_W), .MUL_STAGES(MUL_STAGES), .DIV_ROWS(DIV_ROWS),
                   .FOLD(FOLD), .SIDE_W(W + TAG_W)) u_l9 (
        .clk(clk), .rst(rst), .in_valid_i(v8), .in_ready_o(r9),
        .det_i(y8[0 +: W]), .num_i({y8[W +: W], s8[S8-1 -: 2*W]}), .ok_i(!s8[W+TAG_W]),
        .side_i(s8[W+TAG_W-1:0]),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i), .y_o(y10), .ok_o(ok10),
        .side_o(s10)
    );
    wire [W-1:0] res_t = y10[2*W +: W];
    wire [W-1:0] res_v = y10[W +: W];
    wire [W-1:0] res_u = y10[0 +: W];
    assign tag_o = s10[TAG_W-1:0];
    wire [W-1:0] tmin_s = s10[TAG_W +: W];
    wire t_lt, t_eq, unused_t_un;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_tmin (
        .a_i(tmin_s), .b_i(res_t), .lt_o(t_lt), .eq_o(t_eq), .unord_o(unused_t_un)
    );
    assign res_o = {res_v, res_u, res_t, ok10 && (t_lt || t_eq)};
endmodule
`default_nettype wire
