`default_nettype none
// rt_box_pipe: pipelined slab test of both child boxes of a BVH node, one node per cycle.
//
// Takes a whole node (the 12 bounds of its two children, as a wide fetch delivers them) with
// the ray it is tested against (origin, 1/d, the interval [tmin, tbest]) and a tag (e.g. the
// ray context), every cycle, and returns both children's entry distances and conservative hit
// flags with that tag, in order. The arithmetic is golden.box_test's, operation for
// operation: per bound, t = (bound - o_a) * inv_a (12 fp_add, then 12 fp_mul side by side);
// per child, the slab accumulator swaps (t_lo, t_hi) when inv_a is negative and narrows
// [tmin, tbest] axis by axis x, y, z, NaN-safely, tn = (tn < t0) ? t0 : tn and
// tf = (t1 < tf) ? t1 : tf (fp_cmp; a registered stage per axis); then rt_box_widen decides
// hit = !(tf*K < tn), the one place the widening rule lives. Emptiness of a child (a leaf
// with zero triangles) is the caller's business; its inverted box already misses.
//
// Pipeline: ADD_STAGES + MUL_STAGES + 3 + MUL_STAGES cycles from a node to its result. The
// adders and the multipliers are fp_lanes groups (lockstep lanes, the ray riding along as
// side data); each stage holds while its successor is full and stalled, so the
// unit takes one node per cycle while out_ready_i is high. in_ready_o depends
// combinationally on out_ready_i.
// FOLD = F > 1 runs the 12 subtractions and 12 products on ceil(12 / F) operators each
// (fp_lanes folding): one node per F cycles, the same arithmetic.
//
// Drive: present a node on in_*_i with in_valid_i and keep it stable until in_ready_o (the
// transfer is on a rising edge with both high); take results with out_ready_i.
// Bounds: bounds_i[W*k +: W] is word k of the node record: c0.lo_x c0.hi_x c0.lo_y c0.hi_y
// c0.lo_z c0.hi_z, then the same for c1 (docs/architecture.md "Scene memory").
module rt_box_pipe #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits (>= 3)
    parameter integer ADD_STAGES = 2,   // fp_add latency
    parameter integer MUL_STAGES = 2,   // fp_mul latency
    parameter integer TAG_W      = 8,   // width of the tag carried along with each node
    parameter integer FOLD       = 1    // fp_lanes FOLD: a node per FOLD cycles, fewer ops
) (
    input  wire                      clk,
    input  wire                      rst,
    // node + ray in
    input  wire                      in_valid_i,
    output wire                      in_ready_o,
    // word k at [k*W +: W]: o.x o.y o.z 1/d.x 1/d.y 1/d.z tmin tbest (as rt_box)
    input  wire [8*(EXP_W+MAN_W+1)-1:0] ray_i,
    input  wire [12*(EXP_W+MAN_W+1)-1:0] bounds_i,
    input  wire [TAG_W-1:0]          tag_i,
    // result out
    output wire                      out_valid_o,
    input  wire                      out_ready_i,
    output wire [2*(EXP_W+MAN_W+1)+1:0] res_o,   // {tn1, tn0, hit1, hit0} (as rt_box)
    output wire [TAG_W-1:0]          tag_o
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer NB = 12;                     // bounds per node
    localparam integer AT_W = 5 * W + TAG_W;        // side data through the adders
    localparam integer MT_W = 3 + 2 * W + TAG_W;    // side data through the multipliers

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .MAN_MIN(3), .TAG_W(TAG_W),
               .COUNTS_OK(ADD_STAGES >= 1 && MUL_STAGES >= 1 && FOLD >= 1)) u_check ();

    // axis of record word k: (k mod 6) / 2
    function integer axis_of;
        input integer kk;
        axis_of = (kk % 6) / 2;
    endfunction

    wire [3*W-1:0] org = ray_i[0 +: 3*W];

    // ---------------------------------------------------------------- bound - origin
    wire [NB*W-1:0] org_k, inv_k;            // origin / 1/d component of each bound's axis
    genvar k;
    generate
        for (k = 0; k < NB; k = k + 1) begin : g_axis_of
            assign org_k[W*k +: W] = org[W*axis_of(k) +: W];
        end
    endgenerate
    wire            add_vld, mul_rdy;
    wire [NB*W-1:0] add_y;
    wire [AT_W-1:0] add_side;
    fp_lanes #(.OP(0), .LANES(NB), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES),
               .FOLD(FOLD), .SIDE_W(AT_W)) u_sub (
        .clk(clk), .rst(rst), .in_valid_i(in_valid_i), .in_ready_o(in_ready_o),
        .a_i(bounds_i), .b_i(org_k), .sub_i({NB{1'b1}}),
        .side_i({ray_i[3*W +: 3*W], ray_i[7*W +: W], ray_i[6*W +: W], tag_i}),
        .out_valid_o(add_vld), .out_ready_i(mul_rdy), .y_o(add_y), .side_o(add_side)
    );

    // ---------------------------------------------------------------- * 1/d
    wire [3*W-1:0]  a_inv   = add_side[AT_W-1 -: 3*W];
    wire [W-1:0]    a_tbest = add_side[TAG_W + W +: W];
    wire [W-1:0]    a_tmin  = add_side[TAG_W +: W];
    wire [TAG_W-1:0] a_tag  = add_side[TAG_W-1:0];
    generate
        for (k = 0; k < NB; k = k + 1) begin : g_inv_of
            assign inv_k[W*k +: W] = a_inv[W*axis_of(k) +: W];
        end
    endgenerate
    wire            mul_vld, slab_rdy;
    wire [NB*W-1:0] mul_y;
    wire [MT_W-1:0] mul_side;
    fp_lanes #(.OP(1), .LANES(NB), .EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES),
               .FOLD(FOLD), .SIDE_W(MT_W)) u_mul (
        .clk(clk), .rst(rst), .in_valid_i(add_vld), .in_ready_o(mul_rdy),
        .a_i(add_y), .b_i(inv_k), .sub_i({NB{1'b0}}),
        .side_i({a_inv[3*W-1], a_inv[2*W-1], a_inv[W-1], a_tbest, a_tmin, a_tag}),
        .out_valid_o(mul_vld), .out_ready_i(slab_rdy), .y_o(mul_y), .side_o(mul_side)
    );

    // ---------------------------------------------------------------- slab accumulator
    // one axis per registered stage (pipe_reg): stage a narrows both children's intervals by
    // axis a; each stage word is {tag, signs of inv, tf1 tn1 tf0 tn0, the 12 products}
    localparam integer SW = TAG_W + 3 + 4 * W + NB * W;
    wire [4*SW-1:0] sd;                          // the word into stage a (a = 3: out)
    wire [3:0]      sv, sr;                      // its valid / ready
    wire [2:0]       m_neg   = mul_side[MT_W-1 -: 3];        // sign of inv_z, inv_y, inv_x
    wire [W-1:0]     m_tbest = mul_side[TAG_W + W +: W];
    wire [W-1:0]     m_tmin  = mul_side[TAG_W +: W];
    wire [TAG_W-1:0] m_tag   = mul_side[TAG_W-1:0];
    assign sd[0 +: SW] = {m_tag, m_neg, m_tbest, m_tmin, m_tbest, m_tmin, mul_y};
    genvar c, a;
    generate
        for (a = 0; a < 3; a = a + 1) begin : g_axis
            wire [SW-1:0]    in  = sd[SW*a +: SW];
            wire [NB*W-1:0]  ys  = in[0 +: NB*W];
            wire [4*W-1:0]   iv  = in[NB*W +: 4*W];
            // verilator lint_off UNUSEDSIGNAL
            wire [2:0]       neg = in[NB*W+4*W +: 3];     // (stage a uses bit a)
            // verilator lint_on UNUSEDSIGNAL
            wire [4*W-1:0]   nv;                   // the intervals after axis a
            for (c = 0; c < 2; c = c + 1) begin : g_child
                wire [W-1:0] t_lo = ys[W*(6*c + 2*a) +: W];
                wire [W-1:0] t_hi = ys[W*(6*c + 2*a + 1) +: W];
                wire [W-1:0] t0 = neg[a] ? t_hi : t_lo;
                wire [W-1:0] t1 = neg[a] ? t_lo : t_hi;
                wire [W-1:0] tn = iv[W*(2*c) +: W];
                wire [W-1:0] tf = iv[W*(2*c + 1) +: W];
                wire lt_n, lt_f, unused_eq_n, unused_eq_f, unused_un_n, unused_un_f;
                fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_near (
                    .a_i(tn), .b_i(t0), .lt_o(lt_n), .eq_o(unused_eq_n), .unord_o(unused_un_n)
                );
                fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_far (
                    .a_i(t1), .b_i(tf), .lt_o(lt_f), .eq_o(unused_eq_f), .unord_o(unused_un_f)
                );
                assign nv[W*(2*c) +: W]     = lt_n ? t0 : tn;
                assign nv[W*(2*c + 1) +: W] = lt_f ? t1 : tf;
            end
            pipe_reg #(.WIDTH(SW)) u_stage (
                .clk(clk), .rst(rst), .in_valid_i(sv[a]), .in_ready_o(sr[a]),
                .in_data_i({in[SW-1 -: TAG_W + 3], nv, ys}),
                .out_valid_o(sv[a+1]), .out_ready_i(sr[a+1]), .out_data_o(sd[SW*(a+1) +: SW]));
        end
    endgenerate
    assign sv[0]    = mul_vld;
    assign slab_rdy = sr[0];
    wire             slab_vld_q = sv[3];
    wire             wid_rdy0;
    assign sr[3] = wid_rdy0;
    wire [SW-1:0]    slab   = sd[3*SW +: SW];
    wire [W-1:0]     tn0_q  = slab[NB*W +: W];
    wire [W-1:0]     tf0_q  = slab[NB*W+W +: W];
    wire [W-1:0]     tn1_q  = slab[NB*W+2*W +: W];
    wire [W-1:0]     tf1_q  = slab[NB*W+3*W +: W];
    wire [TAG_W-1:0] slab_tag_q = slab[SW-1 -: TAG_W];

    // ---------------------------------------------------------------- widening, hit
    wire wid_rdy1, wid_vld1;
    wire hit0, hit1;
    wire [W-1:0] tn0, tn1;
    wire unused_tag1;
    rt_box_widen #(.EXP_W(EXP_W), .MAN_W(MAN_W), .MUL_STAGES(MUL_STAGES), .TAG_W(TAG_W)) u_wid0 (
        .clk(clk), .rst(rst),
        .in_valid_i(slab_vld_q), .in_ready_o(wid_rdy0),
        .tn_i(tn0_q), .tf_i(tf0_q), .tag_i(slab_tag_q),
        .out_valid_o(out_valid_o), .out_ready_i(out_ready_i),
        .tn_o(tn0), .hit_o(hit0), .tag_o(tag_o)
    );
    rt_box_widen #(.EXP_W(EXP_W), .MAN_W(MAN_W), .MUL_STAGES(MUL_STAGES), .TAG_W(1)) u_wid1 (
        .clk(clk), .rst(rst),
        .in_valid_i(slab_vld_q), .in_ready_o(wid_rdy1),
        .tn_i(tn1_q), .tf_i(tf1_q), .tag_i(1'b0),
        .out_valid_o(wid_vld1), .out_ready_i(out_ready_i),
        .tn_o(tn1), .hit_o(hit1), .tag_o(unused_tag1)
    );

    assign res_o = {tn1, tn0, hit1, hit0};

    // The two widening units move in lockstep (same valid, same ready): u_wid0 speaks for both.
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, wid_rdy1, wid_vld1, unused_tag1, slab[NB*W-1:0],
                       slab[NB*W+4*W +: 3]};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
