`default_nettype none
// rt_tri_pipe: pipelined Moller-Trumbore ray/triangle test, one triangle per cycle.
//
// Takes a triangle record's p0 e1 e2 n words with the ray it is tested against (origin,
// direction, tmin) and a tag, every cycle, and returns t, u, v and hit = ok && tmin <= t,
// where ok is every part of golden.tri_test's hit condition except the two t compares'
// second one: det != 0, det not NaN, 1/det != 0 and the edge tests of rt_mt_edge
// (u, v >= -tau, u + v <= 1 + tau). t < tbest is the caller's, at retire time and in record
// order, exactly as for rt_tri_wt_pipe (docs/architecture.md "Many rays in flight"); the two
// units have the same parameters, handshake and outputs, and differ only in the per-ray
// inputs (d here, the shear constants there) and the record words they read (12 here: the
// Moller-Trumbore record p0 e1 e2 n; 9 there: p0 p1 p2). Operation for operation as
// golden._tri_test (and rt_tri):
//   L1  c = p0 - o                                            3 fp_add
//   L2  the six products of r = c x d, d*n, c*n               12 fp_mul
//   L3  r = c x d; d0n0 + d1n1; c0n0 + c1n1                   5 fp_add
//   L4  e2*r, e1*r (per component)                            6 fp_mul
//   L5  det = (.) + d2n2, tn = (.) + c2n2, the first sums     4 fp_add
//       of un = e2.r and e1.r
//   L6  un, vn = -(e1.r)                                      2 fp_add
//   L7  1/det; det == 0 or NaN                  fp_div_pipe  } rt_tri_scale (as
//   L8  t = tn/det, u = un/det, v = vn/det; 1/det != 0 3 fp_mul } rt_tri_wt_pipe's L9, L10)
//   L9  s = u + v; edge tests; tmin <= t                      1 fp_add
// Latency 5*ADD_STAGES + 3*MUL_STAGES + fp_div_pipe's (DIV_ROWS); each layer is an fp_lanes
// group (lockstep lanes, side data riding along), so the whole unit stalls as one pipeline
// and takes one triangle per cycle while out_ready_i is high; in_ready_o depends
// combinationally on out_ready_i.
// FOLD = F > 1 runs each layer of L lanes on ceil(L / F) operators (fp_lanes folding): one
// triangle per F cycles at most, each layer P - 1 cycles longer (P = its phases), the same
// arithmetic - for a core whose triangle unit is busy a fraction of the time; in_ready_o
// then depends on the first layer's registers only.
//
// Drive: present the record (rec_i[W*k +: W] = record word k: p0.x p0.y p0.z e1.x ... n.z),
// the ray and the tag with in_valid_i, stable until in_ready_o; take results with
// out_ready_i. t, u, v are defined for every test (hit or not).
module rt_tri_pipe #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits
    parameter integer ADD_STAGES = 2,   // fp_add latency
    parameter integer MUL_STAGES = 2,   // fp_mul latency
    parameter integer DIV_ROWS   = 1,   // fp_div_pipe rows per stage
    parameter integer TAG_W      = 8,   // width of the tag carried along
    parameter integer FOLD       = 1,   // fp_lanes FOLD: a triangle per FOLD cycles, fewer ops
    parameter integer EDGE_TOL   = 16   // edge tolerance in ulps of 1 (rt_mt_edge)
) (
    input  wire                     clk,
    input  wire                     rst,
    // triangle + ray in
    input  wire                     in_valid_i,
    output wire                     in_ready_o,
    // word k at [k*W +: W]: o.x o.y o.z d.x d.y d.z tmin
    input  wire [7*(EXP_W+MAN_W+1)-1:0] ray_i,
    input  wire [5:0]               k_i,          // rt_tri_wt_pipe's shear axes: unused here
    // the record, word k at [k*W +: W]: p0 e1 e2 n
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
    localparam integer TT   = W + TAG_W;      // tmin and tag, at the bottom of every side
    wire unused_k = &{1'b0, k_i};                  // the shear axes: watertight only

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W),
               .COUNTS_OK(ADD_STAGES >= 1 && MUL_STAGES >= 1 && DIV_ROWS >= 1 && FOLD >= 1))
        u_check ();

    // record words
    wire [3*W-1:0] p0 = rec_i[0 +: 3*W];
    wire [3*W-1:0] e1 = rec_i[3*W +: 3*W];
    wire [3*W-1:0] e2 = rec_i[6*W +: 3*W];
    wire [3*W-1:0] nn = rec_i[9*W +: 3*W];
    wire [3*W-1:0] dd = ray_i[3*W +: 3*W];

    // ---------------------------------------------------------------- L1: c = p0 - o
    localparam integer S1 = 12 * W + TT;      // n e2 e1 d | tmin tag
    wire           v1, r2;
    wire [3*W-1:0] c;
    wire [S1-1:0]  s1;
    fp_lanes #(.OP(0), .LANES(3), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S1)) u_l1 (
        .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .a_i(p0), .b_i(ray_i[0 +: 3*W]), .sub_i(3'b111),
        .side_i({nn, e2, e1, dd, ray_i[6*W +: W], tag_i}),
        .out_valid_o(v1), .out_ready_i(r2), .y_o(c), .side_o(s1)
    );
    wire [W-1:0] c0 = c[0 +: W], c1 = c[W +: W], c2 = c[2*W +: W];
    wire [W-1:0] d0 = s1[TT +: W], d1 = s1[TT+W +: W], d2 = s1[TT+2*W +: W];
    wire [W-1:0] n0 = s1[TT+9*W +: W], n1 = s1[TT+10*W +: W], n2 = s1[TT+11*W +: W];

    // ---------------------------------------------------------------- L2: products
    // lanes: c1*d2 c2*d1 | c2*d0 c0*d2 | c0*d1 c1*d0 | d0*n0 d1*n1 d2*n2 | c0*n0 c1*n1 c2*n2
    localparam integer S2 = 6 * W + TT;       // e2 e1 | tmin tag
    wire            v2, r3;
    wire [12*W-1:0] y2;
    wire [S2-1:0]   s2;
    fp_lanes #(.OP(1), .LANES(12), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES),
               .FOLD(FOLD), .SIDE_W(S2)) u_l2 (
        .clk(clk), .rst(rst), .in_valid_i(v1), .in_ready_o(r2),
        .a_i({c2, c1, c0, d2, d1, d0, c1, c0, c0, c2, c2, c1}),
        .b_i({n2, n1, n0, n2, n1, n0, d0, d1, d2, d0, d1, d2}), .sub_i(12'd0),
        .side_i({s1[TT+3*W +: 6*W], s1[TT-1:0]}),
        .out_valid_o(v2), .out_ready_i(r3), .y_o(y2), .side_o(s2)
    );
    function [W-1:0] lane;                    // lane k of a y vector
        input [12*W-1:0] y;
        input integer    k;
        lane = y[W*k +: W];
    endfunction

    // ---------------------------------------------------------------- L3: r, partial sums
    // lanes: r0 = p0 - p1, r1 = p2 - p3, r2 = p4 - p5, d0n0 + d1n1, c0n0 + c1n1
    localparam integer S3 = 8 * W + TT;       // c2n2 d2n2 e2 e1 | tmin tag
    wire           v3, r4;
    wire [5*W-1:0] y3;
    wire [S3-1:0]  s3;
    fp_lanes #(.OP(0), .LANES(5), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S3)) u_l3 (
        .clk(clk), .rst(rst), .in_valid_i(v2), .in_ready_o(r3),
        .a_i({lane(y2, 9), lane(y2, 6), lane(y2, 4), lane(y2, 2), lane(y2, 0)}),
        .b_i({lane(y2, 10), lane(y2, 7), lane(y2, 5), lane(y2, 3), lane(y2, 1)}),
        .sub_i(5'b00111), .side_i({lane(y2, 11), lane(y2, 8), s2}),
        .out_valid_o(v3), .out_ready_i(r4), .y_o(y3), .side_o(s3)
    );
    wire [3*W-1:0] rr   = y3[0 +: 3*W];
    wire [3*W-1:0] e1_3 = s3[TT +: 3*W], e2_3 = s3[TT+3*W +: 3*W];

    // ---------------------------------------------------------------- L4: e2*r, e1*r
    localparam integer S4 = 4 * W + TT;       // c2n2 d2n2 tn01 det01 | tmin tag
    wire           v4, r5;
    wire [6*W-1:0] y4;                        // e2.x*r0 e2.y*r1 e2.z*r2 e1.x*r0 ...
    wire [S4-1:0]  s4;
    fp_lanes #(.OP(1), .LANES(6), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES),
               .FOLD(FOLD), .SIDE_W(S4)) u_l4 (
        .clk(clk), .rst(rst), .in_valid_i(v3), .in_ready_o(r4),
        .a_i({e1_3, e2_3}), .b_i({rr, rr}), .sub_i(6'd0),
        .side_i({s3[S3-1 -: 2*W], y3[3*W +: 2*W], s3[TT-1:0]}),
        .out_valid_o(v4), .out_ready_i(r5), .y_o(y4), .side_o(s4)
    );

    // ---------------------------------------------------------------- L5: det, tn, sums
    // lanes: det = det01 + d2n2, tn = tn01 + c2n2, e2x*r0 + e2y*r1, e1x*r0 + e1y*r1
    localparam integer S5 = 2 * W + TT;       // e1z*r2 e2z*r2 | tmin tag
    wire           v5, r6;
    wire [4*W-1:0] y5;
    wire [S5-1:0]  s5;
    fp_lanes #(.OP(0), .LANES(4), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S5)) u_l5 (
        .clk(clk), .rst(rst), .in_valid_i(v4), .in_ready_o(r5),
        .a_i({y4[3*W +: W], y4[0 +: W], s4[TT+W +: W], s4[TT +: W]}),
        .b_i({y4[4*W +: W], y4[W +: W], s4[TT+3*W +: W], s4[TT+2*W +: W]}), .sub_i(4'd0),
        .side_i({y4[5*W +: W], y4[2*W +: W], s4[TT-1:0]}),
        .out_valid_o(v5), .out_ready_i(r6), .y_o(y5), .side_o(s5)
    );

    // ---------------------------------------------------------------- L6: un, e1.r
    localparam integer S6 = 2 * W + TT;       // tn det | tmin tag
    wire           v6, r7;
    wire [2*W-1:0] y6;                        // un, e1.r
    wire [S6-1:0]  s6;
    fp_lanes #(.OP(0), .LANES(2), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S6)) u_l6 (
        .clk(clk), .rst(rst), .in_valid_i(v5), .in_ready_o(r6),
        .a_i(y5[2*W +: 2*W]), .b_i(s5[TT +: 2*W]), .sub_i(2'b00),
        .side_i({y5[W +: W], y5[0 +: W], s5[TT-1:0]}),
        .out_valid_o(v6), .out_ready_i(r7), .y_o(y6), .side_o(s6)
    );
    wire [W-1:0] vn6 = {~y6[2*W-1], y6[2*W-2:W]};    // vn = -(e1.r)

    // ---------------------------------------------------------------- L7, L8: 1/det; t u v
    // (rt_tri_scale: det == 0 or NaN, 1/det != 0; lanes un, vn, tn -> u, v, t)
    localparam integer S8 = 1 + TT;           // ok | tmin tag
    wire           v8, r9;
    wire [3*W-1:0] y8;                        // u v t
    wire [S8-1:0]  s8;
    rt_tri_scale #(.EXP_W(EXP_W), .MAN_W(MAN_W), .MUL_STAGES(MUL_STAGES), .DIV_ROWS(DIV_ROWS),
                   .FOLD(FOLD), .SIDE_W(TT)) u_l7 (
        .clk(clk), .rst(rst), .in_valid_i(v6), .in_ready_o(r7),
        .det_i(s6[TT +: W]), .num_i({s6[S6-1 -: W], vn6, y6[0 +: W]}), .ok_i(1'b1),
        .side_i(s6[TT-1:0]),
        .out_valid_o(v8), .out_ready_i(r9), .y_o(y8), .ok_o(s8[TT]), .side_o(s8[TT-1:0])
    );

    // ---------------------------------------------------------------- L9: u + v, compares
    localparam integer S9 = 3 * W + 1 + TT;   // t v u ok | tmin tag
    wire [W-1:0]  s_uv;
    wire [S9-1:0] s9;
    fp_lanes #(.OP(0), .LANES(1), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(S9)) u_l9 (
        .clk(clk), .rst(rst), .in_valid_i(v8), .in_ready_o(r9),
        .a_i(y8[0 +: W]), .b_i(y8[W +: W]), .sub_i(1'b0), .side_i({y8, s8}),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i), .y_o(s_uv), .side_o(s9)
    );
    wire [W-1:0] res_u = s9[TT+1 +: W];
    wire [W-1:0] res_v = s9[TT+1+W +: W];
    wire [W-1:0] res_t = s9[TT+1+2*W +: W];
    assign tag_o = s9[TAG_W-1:0];
    wire [W-1:0] tmin_s = s9[TAG_W +: W];
    wire edges_ok, t_lt, t_eq, unused_t_un;
    rt_mt_edge #(.EXP_W(EXP_W), .MAN_W(MAN_W), .EDGE_TOL(EDGE_TOL)) u_edge (
        .u_i(res_u), .v_i(res_v), .s_i(s_uv), .inside_o(edges_ok)
    );
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_tmin (
        .a_i(tmin_s), .b_i(res_t), .lt_o(t_lt), .eq_o(t_eq), .unord_o(unused_t_un)
    );
    assign res_o = {res_v, res_u, res_t, s9[TT] && edges_ok && (t_lt || t_eq)};
endmodule
`default_nettype wire
