`default_nettype none
// verilator lint_off PINCONNECTEMPTY
// (unused outputs of the comparators are left open on purpose)
// rt_box: streaming slab test of the two child boxes of one BVH node record.
//
// Feed the 12 bound words of a node record, in record order (c0.lo_x c0.hi_x c0.lo_y c0.hi_y
// c0.lo_z c0.hi_z, then the same for c1), on the word stream. Each word flows through the
// adder (bound - origin) and the multiplier (* 1/d of its axis) of an rt_fpu connected to the
// fpu_q_o / fpu_r_i client port (tags 0..13; any latency, results in order); the slab accumulator pairs the
// lo/hi distances of each axis, swaps them when 1/d is negative, and narrows the running
// interval NaN-safely: tn = (t0 > tn) ? t0 : tn, tf = (t1 < tf) ? t1 : tf, starting from
// [tmin, tbest]. The test is conservative for every sign: each child's final tf goes through
// the same fp_mul once more, in a slot the word stream leaves free, times K = 1 + 4*2^-MAN_W
// (1 + 2*gamma(3) rounded up) when tf is positive and K_LO = 1 - 7*2^-(MAN_W+1) (1 - 2*gamma(3)
// rounded down) when its sign bit is set, so the exit always moves away from the entry
// (docs/arithmetic.md), and hit = !(tf*K < tn). After the widened tf of child 1
// has left the multiplier, one result carries both children's entry distances and hit flags;
// emptiness of a child (leaf with zero triangles) is the caller's business, its inverted box
// already misses.
//
// Drive: hold the ray inputs (origin, 1/d, tmin, tbest) stable from the first word of a node
// until its result is taken. The word stream is valid/ready; word_ready_o only drops while a
// finished result waits for res_ready_i, so a caller that takes each result before sending the
// next node may stream words at one per cycle from a memory that cannot be stalled (with
// pipelined units that accept an operation per cycle, as rt_fpu's do).
module rt_box #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23   // float fraction bits
) (
    input  wire                   clk,
    input  wire                   rst,
    // ray, stable while a node is in flight
    // word k at [k*W +: W]: o.x o.y o.z 1/d.x 1/d.y 1/d.z tmin tbest
    input  wire [8*(EXP_W+MAN_W+1)-1:0] ray_i,
    // bound word stream, 12 words per node
    input  wire                   word_valid_i,
    output wire                   word_ready_o,
    input  wire [EXP_W+MAN_W:0]   word_i,
    // result stream, one per node
    output wire                   res_valid_o,
    input  wire                   res_ready_i,
    output wire [2*(EXP_W+MAN_W+1)+1:0] res_o,   // {tn1, tn0, hit1, hit0}
    // rt_fpu client port (rt_fpu_bus.vh): adder (always a - b) and multiplier; 5-bit tags,
    // the top bit always 0; no divisions
    output wire [6*(EXP_W+MAN_W+1)+17:0] fpu_q_o,
    input  wire [3*(EXP_W+MAN_W+1)+16:0] fpu_r_i
);
    `include "rt_protocol.vh"

    localparam integer W = 1 + EXP_W + MAN_W;
    `include "rt_fpu_bus.vh"
    // bound words of a node record (fw/protocol.toml [layout]: c0 lo_x hi_x lo_y hi_y lo_z
    // hi_z, c1 the same, then the two meta words): the last of child 0 and of child 1
    localparam integer NBOUND  = NODE_WORDS - 2;
    localparam integer LAST0   = NBOUND / 2 - 1;
    localparam integer LAST1   = NBOUND - 1;
    localparam [3:0]   W_LAST0 = LAST0[3:0];
    localparam [3:0]   W_LAST1 = LAST1[3:0];

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .MAN_MIN(3)) u_check ();
    generate
        if (NBOUND != 12) begin : g_bad_layout         // two children x three slabs x lo, hi
            rtunit_param_error_rt_box_node_words u_err();
        end
    endgenerate

    // Widening constant K = 1 + 4 ulp(1): 2*gamma(3) = 6u/(1-3u) with u = 2^-(MAN_W+1) is
    // 3/(1-3u) ulps of 1, strictly between 3 and 4 for MAN_W >= 3, so rounding 1 + 2*gamma(3)
    // up to the format gives the fraction field 4.
    localparam [W-1:0] K_WIDEN = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {(MAN_W-3){1'b0}}, 3'b100};
    // Negative exits: K_LO = 1 - 7u with u = 2^-(MAN_W+1), the largest value at or below
    // 1 - 2*gamma(3) = 1 - 6u/(1-3u) (below 1 the spacing is u): exponent bias-1, fraction
    // 2^MAN_W - 7.
    localparam [W-1:0] K_LO = {1'b0, 1'b0, {(EXP_W-2){1'b1}}, 1'b0, {(MAN_W-3){1'b1}}, 3'b001};
    // multiplier tags: 0..11 bound words, 12/13 the widening of child 0/1
    localparam [3:0] TAG_W0 = W_LAST1 + 4'd1, TAG_W1 = W_LAST1 + 4'd2;

    // ---------------------------------------------------------------- word index and axis
    reg  [3:0] widx_q;               // index of the next word accepted (0..11)
    wire       in_fire = word_valid_i && word_ready_o;

    always @(posedge clk) begin
        if (rst) widx_q <= 4'd0;
        else if (in_fire) widx_q <= (widx_q == W_LAST1) ? 4'd0 : widx_q + 4'd1;
    end

    // axis of word k: (k mod 6) / 2
    function [1:0] axis_of;
        input [3:0] k;
        begin
            case (k)
                4'd0, 4'd1, 4'd6, 4'd7:   axis_of = 2'd0;
                4'd2, 4'd3, 4'd8, 4'd9:   axis_of = 2'd1;
                default:                  axis_of = 2'd2;
            endcase
        end
    endfunction

    // component k (0 x, 1 y, 2 z) of the origin or of 1/d
    wire [3*W-1:0] org_v = ray_i[0 +: 3*W];
    wire [3*W-1:0] inv_v = ray_i[3*W +: 3*W];
    `include "rt_vec3.vh"
    wire [W-1:0] org_sel = vec3_axis(org_v, axis_of(widx_q));

    // ---------------------------------------------------------------- bound - origin
    wire         sub_valid, sub_ready;
    wire [W-1:0] sub_y;
    wire [3:0]   sub_tag;

    assign word_ready_o    = fpu_r_i[FR_ADD_RDY];
    assign sub_valid       = fpu_r_i[FR_ADD_V];
    assign sub_y           = fpu_r_i[FR_ADD_Y +: W];
    assign sub_tag         = fpu_r_i[FR_ADD_TAG +: 4];

    // ---------------------------------------------------------------- * 1/d, or tf * K
    // The multiplier takes the bound words from the subtractor; in a cycle without one it
    // takes a pending widening (child 0 first), so the word stream is never held up.
    reg          wpend0_q, wpend1_q;  // tf of child 0 / 1 is final and waits for * K
    reg  [W-1:0] tn_q, tf_q;         // running interval of the current child
    reg  [W-1:0] tn0_q, tf0_q;       // finished child 0 (tf0 widened once tag 12 is back)
    reg  [W-1:0] tn1_q, tf1_q;       // finished child 1 (tf1 widened once tag 13 is back)
    wire         widen_issue = !sub_valid && (wpend0_q || wpend1_q);
    wire [W-1:0] inv_sel = vec3_axis(inv_v, axis_of(sub_tag));

    wire         t_valid;
    wire         t_ready;
    wire [W-1:0] t_y;
    wire [3:0]   t_tag;
    wire         mul_in_ready;
    wire [W-1:0] tf_wide = wpend0_q ? tf0_q : tf1_q;
    wire [W-1:0] mul_a   = sub_valid ? sub_y   : tf_wide;
    wire [W-1:0] mul_b   = sub_valid ? inv_sel : (tf_wide[W-1] ? K_LO : K_WIDEN);
    wire [3:0]   mul_tag = sub_valid ? sub_tag : (wpend0_q ? TAG_W0 : TAG_W1);
    wire         widen_fire = widen_issue && mul_in_ready;
    assign sub_ready = mul_in_ready;

    assign mul_in_ready    = fpu_r_i[FR_MUL_RDY];
    assign t_valid         = fpu_r_i[FR_MUL_V];
    assign t_y             = fpu_r_i[FR_MUL_Y +: W];
    assign t_tag           = fpu_r_i[FR_MUL_TAG +: 4];
    assign fpu_q_o = fq_pack(word_valid_i, word_i, org_sel, 1'b1, {1'b0, widx_q}, sub_ready,
                             sub_valid || widen_issue, mul_a, mul_b, {1'b0, mul_tag}, t_ready,
                             1'b0, {W{1'b0}}, {W{1'b0}}, 1'b0, 1'b1);

    // ---------------------------------------------------------------- slab accumulator
    reg  [W-1:0] tlo_q;              // distance to the lo plane of the current axis
    reg          res_valid_q;

    assign t_ready = !res_valid_q || res_ready_i;
    wire t_fire = t_valid && t_ready;

    wire [W-1:0] inv_t   = vec3_axis(inv_v, axis_of(t_tag));
    wire         inv_neg = inv_t[W-1];

    // first axis of a child starts from [tmin, tbest]
    wire         first_axis = (t_tag == 4'd1) || (t_tag == 4'd7);
    wire [W-1:0] run_tn = first_axis ? ray_i[6*W +: W] : tn_q;
    wire [W-1:0] run_tf = first_axis ? ray_i[7*W +: W] : tf_q;
    wire [W-1:0] t0 = inv_neg ? t_y   : tlo_q;
    wire [W-1:0] t1 = inv_neg ? tlo_q : t_y;

    wire lt_tn_t0, lt_t1_tf;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_near (
        .a_i(run_tn), .b_i(t0), .lt_o(lt_tn_t0), .eq_o(), .unord_o()
    );
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_far (
        .a_i(t1), .b_i(run_tf), .lt_o(lt_t1_tf), .eq_o(), .unord_o()
    );
    wire [W-1:0] new_tn = lt_tn_t0 ? t0 : run_tn;
    wire [W-1:0] new_tf = lt_t1_tf ? t1 : run_tf;

    always @(posedge clk) begin
        if (rst) begin
            res_valid_q <= 1'b0;
            wpend0_q    <= 1'b0;
            wpend1_q    <= 1'b0;
        end else begin
            if (res_valid_q && res_ready_i) res_valid_q <= 1'b0;
            if (t_fire && t_tag == TAG_W1) res_valid_q <= 1'b1;
            if (t_fire && t_tag == W_LAST0) wpend0_q <= 1'b1;
            else if (widen_fire && wpend0_q) wpend0_q <= 1'b0;
            if (t_fire && t_tag == W_LAST1) wpend1_q <= 1'b1;
            else if (widen_fire && !wpend0_q) wpend1_q <= 1'b0;
        end
    end

    always @(posedge clk) begin
        if (t_fire && t_tag == TAG_W0) tf0_q <= t_y;
        if (t_fire && t_tag == TAG_W1) tf1_q <= t_y;
        if (t_fire && t_tag < TAG_W0) begin
            if (!t_tag[0]) begin
                tlo_q <= t_y;
            end else begin
                tn_q <= new_tn;
                tf_q <= new_tf;
                if (t_tag == W_LAST0) begin
                    tn0_q <= new_tn;
                    tf0_q <= new_tf;
                end
                if (t_tag == W_LAST1) begin
                    tn1_q <= new_tn;
                    tf1_q <= new_tf;
                end
            end
        end
    end

    // ---------------------------------------------------------------- result
    wire miss0, miss1;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_hit0 (
        .a_i(tf0_q), .b_i(tn0_q), .lt_o(miss0), .eq_o(), .unord_o()
    );
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_hit1 (
        .a_i(tf1_q), .b_i(tn1_q), .lt_o(miss1), .eq_o(), .unord_o()
    );

    assign res_valid_o = res_valid_q;
    assign res_o       = {tn1_q, tn0_q, !miss1, !miss0};
    // the tags' top bits are 0 by construction (unused on the way back); no divisions
    // verilator lint_off UNUSEDSIGNAL
    wire unused_r = &{1'b0, fpu_r_i[FR_ADD_TAG+4], fpu_r_i[FR_MUL_TAG+4], fpu_r_i[FR_W-1:FR_DIV_RDY]};
    // verilator lint_on UNUSEDSIGNAL
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
