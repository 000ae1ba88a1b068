`default_nettype none
// verilator lint_off PINCONNECTEMPTY
// (unused outputs of the comparators are left open on purpose)
// rt_tri_wt: watertight ray/triangle test (Woop, Benthin, Wald, JCGT 2013) on a stored
// (p0, p1, p2, n) record.
//
// Per ray (started by ray_start_i, computed in the background on the unit's fp_div while the
// caller traverses boxes): kz = axis of the largest |d| (ordered compares in axis order, ties
// keep the lower axis), kx = (kz+1)%3, ky = (kx+1)%3, swapped when d[kz] < 0;
// Sx = d[kx]/d[kz], Sy = d[ky]/d[kz], Sz = 1/d[kz].
// Per triangle (exactly docs/architecture.md "Watertight triangle test"):
//   A = p0 - o, B = p1 - o, C = p2 - o                       (components in kx, ky, kz order)
//   Ax = A.x - Sx*A.z, Ay = A.y - Sy*A.z, Az = Sz*A.z          (same for B, C)
//   U = Cx*By - Cy*Bx, V = Ax*Cy - Ay*Cx, W = Bx*Ay - By*Ax
//   miss if some of U, V, W are < 0 and some > 0; det = (U+V)+W; miss if det is 0 or NaN
//   T = (U*Az + V*Bz) + W*Cz; inv = 1/det; t = T*inv, u = V*inv, v = W*inv
//   hit = inv != 0 && tmin <= t && t < tbest
// The edge function of a directed edge X->Y is always RNE(RNE(Y.x*X.y) - RNE(Y.y*X.x)), so the
// neighbour that runs the edge the other way computes the same two products and the exactly
// negated difference: a ray through a shared edge or vertex cannot fall between triangles.
//
// Micro-architecture: a fixed program (the ROM below) over a register file, issuing to the
// adder, multiplier and divider of an rt_fpu on the add_* / mul_* / div_* ports (any latency,
// results in order per unit; the divider may be shared, its grant arriving as div_ready_i).
// Operations issue in order, at most one per cycle, as soon as their
// sources are written (a pending bit per register; results return tagged with their
// destination), so independent operations overlap in the pipelines. A check step after det
// ends a miss early (most tests), before the division.
//
// Drive: pulse ray_start_i for one cycle with the new ray already on o_*/d_* and hold the ray
// inputs stable until the next pulse; pulse only while no triangle test is running (after a
// result was taken, before the next record's first word). A pulse while the shear setup is
// still running restarts it. Send the 12 float words of a triangle record (p0.xyz p1.xyz
// p2.xyz n.xyz; n is not used) on the word stream; word_ready_o is high whenever no test is
// running or waiting, so a caller that takes each result before the next record may stream at
// one word per cycle. The test waits for the shear setup where it needs it. The result stream
// presents hit/t/u/v once; t, u, v are meaningful only when hit.
module rt_tri_wt #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23   // float fraction bits
) (
    input  wire                   clk,
    input  wire                   rst,
    // ray: a pulse starts the per-ray setup; inputs stable until the next pulse
    input  wire                   ray_start_i,
    input  wire [EXP_W+MAN_W:0]   o_x_i,
    input  wire [EXP_W+MAN_W:0]   o_y_i,
    input  wire [EXP_W+MAN_W:0]   o_z_i,
    input  wire [EXP_W+MAN_W:0]   d_x_i,
    input  wire [EXP_W+MAN_W:0]   d_y_i,
    input  wire [EXP_W+MAN_W:0]   d_z_i,
    input  wire [EXP_W+MAN_W:0]   tmin_i,
    input  wire [EXP_W+MAN_W:0]   tbest_i,
    // triangle word stream, 12 words per triangle
    input  wire                   word_valid_i,
    output wire                   word_ready_o,
    input  wire [EXP_W+MAN_W:0]   word_i,
    // result stream
    output wire                   res_valid_o,
    input  wire                   res_ready_i,
    output wire                   res_hit_o,
    output wire [EXP_W+MAN_W:0]   res_t_o,
    output wire [EXP_W+MAN_W:0]   res_u_o,
    output wire [EXP_W+MAN_W:0]   res_v_o,
    // rt_fpu adder and multiplier (tag = destination register), divider (tag 1: shear setup,
    // 0: 1/det)
    output wire                   add_valid_o,
    input  wire                   add_ready_i,
    output wire [EXP_W+MAN_W:0]   add_a_o,
    output wire [EXP_W+MAN_W:0]   add_b_o,
    output wire                   add_sub_o,
    output wire [4:0]             add_tag_o,
    input  wire                   add_res_valid_i,
    output wire                   add_res_ready_o,
    input  wire [EXP_W+MAN_W:0]   add_res_i,
    input  wire [4:0]             add_res_tag_i,
    output wire                   mul_valid_o,
    input  wire                   mul_ready_i,
    output wire [EXP_W+MAN_W:0]   mul_a_o,
    output wire [EXP_W+MAN_W:0]   mul_b_o,
    output wire [4:0]             mul_tag_o,
    input  wire                   mul_res_valid_i,
    output wire                   mul_res_ready_o,
    input  wire [EXP_W+MAN_W:0]   mul_res_i,
    input  wire [4:0]             mul_res_tag_i,
    output wire                   div_valid_o,
    input  wire                   div_ready_i,
    output wire [EXP_W+MAN_W:0]   div_a_o,
    output wire [EXP_W+MAN_W:0]   div_b_o,
    output wire                   div_tag_o,
    input  wire                   div_res_valid_i,
    output wire                   div_res_ready_o,
    input  wire [EXP_W+MAN_W:0]   div_res_i,
    input  wire                   div_res_tag_i
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ONE  = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    localparam [W-1:0] ZERO = {W{1'b0}};

    // ---------------------------------------------------------------- register names
    // 0..8 are loaded from the record in (kx, ky, kz) order: p0 -> A, p1 -> B, p2 -> C.
    localparam [4:0] R_AX = 5'd0, R_AY = 5'd1, R_AZ = 5'd2;
    localparam [4:0] R_BX = 5'd3, R_BY = 5'd4, R_BZ = 5'd5;
    localparam [4:0] R_CX = 5'd6, R_CY = 5'd7, R_CZ = 5'd8;
    localparam [4:0] R_T0 = 5'd9,  R_T1 = 5'd10, R_T2 = 5'd11;   // temporaries
    localparam [4:0] R_T3 = 5'd12, R_T4 = 5'd13, R_T5 = 5'd14;   // R_T3 ends as T, then t
    localparam [4:0] R_U  = 5'd15, R_V  = 5'd16, R_W  = 5'd17;   // V, W end as u, v
    localparam [4:0] R_DET = 5'd18;
    localparam integer NREGS = 19;
    // read-only sources
    localparam [4:0] S_SX = 5'd24, S_SY = 5'd25, S_SZ = 5'd26, S_INV = 5'd27;
    localparam [4:0] S_OX = 5'd28, S_OY = 5'd29, S_OZ = 5'd30;   // o[kx], o[ky], o[kz]
    localparam [4:0] S_ONE = 5'd31;

    // ---------------------------------------------------------------- micro-ops
    localparam [2:0] OP_ADD = 3'd0, OP_SUB = 3'd1, OP_MUL = 3'd2, OP_DIV = 3'd3,
                     OP_CHK = 3'd4, OP_END = 3'd7;

    reg [5:0] upc_q;
    reg [2:0] u_op;
    reg [4:0] u_dst, u_a, u_b;

    always @* begin
        u_op = OP_END; u_dst = 5'd0; u_a = 5'd0; u_b = 5'd0;
        case (upc_q)
            // A, B, C = vertices - o
            6'd0:  begin u_op = OP_SUB; u_dst = R_AX; u_a = R_AX; u_b = S_OX; end
            6'd1:  begin u_op = OP_SUB; u_dst = R_AY; u_a = R_AY; u_b = S_OY; end
            6'd2:  begin u_op = OP_SUB; u_dst = R_AZ; u_a = R_AZ; u_b = S_OZ; end
            6'd3:  begin u_op = OP_SUB; u_dst = R_BX; u_a = R_BX; u_b = S_OX; end
            6'd4:  begin u_op = OP_SUB; u_dst = R_BY; u_a = R_BY; u_b = S_OY; end
            6'd5:  begin u_op = OP_SUB; u_dst = R_BZ; u_a = R_BZ; u_b = S_OZ; end
            6'd6:  begin u_op = OP_SUB; u_dst = R_CX; u_a = R_CX; u_b = S_OX; end
            6'd7:  begin u_op = OP_SUB; u_dst = R_CY; u_a = R_CY; u_b = S_OY; end
            6'd8:  begin u_op = OP_SUB; u_dst = R_CZ; u_a = R_CZ; u_b = S_OZ; end
            // shear: Sx*P.z, Sy*P.z, then P.z <- Sz*P.z
            6'd9:  begin u_op = OP_MUL; u_dst = R_T0; u_a = S_SX; u_b = R_AZ; end
            6'd10: begin u_op = OP_MUL; u_dst = R_T1; u_a = S_SY; u_b = R_AZ; end
            6'd11: begin u_op = OP_MUL; u_dst = R_T2; u_a = S_SX; u_b = R_BZ; end
            6'd12: begin u_op = OP_MUL; u_dst = R_T3; u_a = S_SY; u_b = R_BZ; end
            6'd13: begin u_op = OP_MUL; u_dst = R_T4; u_a = S_SX; u_b = R_CZ; end
            6'd14: begin u_op = OP_MUL; u_dst = R_T5; u_a = S_SY; u_b = R_CZ; end
            6'd15: begin u_op = OP_MUL; u_dst = R_AZ; u_a = S_SZ; u_b = R_AZ; end
            6'd16: begin u_op = OP_MUL; u_dst = R_BZ; u_a = S_SZ; u_b = R_BZ; end
            6'd17: begin u_op = OP_MUL; u_dst = R_CZ; u_a = S_SZ; u_b = R_CZ; end
            6'd18: begin u_op = OP_SUB; u_dst = R_AX; u_a = R_AX; u_b = R_T0; end
            6'd19: begin u_op = OP_SUB; u_dst = R_AY; u_a = R_AY; u_b = R_T1; end
            6'd20: begin u_op = OP_SUB; u_dst = R_BX; u_a = R_BX; u_b = R_T2; end
            6'd21: begin u_op = OP_SUB; u_dst = R_BY; u_a = R_BY; u_b = R_T3; end
            6'd22: begin u_op = OP_SUB; u_dst = R_CX; u_a = R_CX; u_b = R_T4; end
            6'd23: begin u_op = OP_SUB; u_dst = R_CY; u_a = R_CY; u_b = R_T5; end
            // edge functions U = Cx*By - Cy*Bx, V = Ax*Cy - Ay*Cx, W = Bx*Ay - By*Ax
            6'd24: begin u_op = OP_MUL; u_dst = R_T0; u_a = R_CX; u_b = R_BY; end
            6'd25: begin u_op = OP_MUL; u_dst = R_T1; u_a = R_CY; u_b = R_BX; end
            6'd26: begin u_op = OP_MUL; u_dst = R_T2; u_a = R_AX; u_b = R_CY; end
            6'd27: begin u_op = OP_MUL; u_dst = R_T3; u_a = R_AY; u_b = R_CX; end
            6'd28: begin u_op = OP_MUL; u_dst = R_T4; u_a = R_BX; u_b = R_AY; end
            6'd29: begin u_op = OP_MUL; u_dst = R_T5; u_a = R_BY; u_b = R_AX; end
            6'd30: begin u_op = OP_SUB; u_dst = R_U;  u_a = R_T0; u_b = R_T1; end
            6'd31: begin u_op = OP_SUB; u_dst = R_V;  u_a = R_T2; u_b = R_T3; end
            6'd32: begin u_op = OP_SUB; u_dst = R_W;  u_a = R_T4; u_b = R_T5; end
            // det = (U + V) + W; sign and det check; 1/det
            6'd33: begin u_op = OP_ADD; u_dst = R_DET; u_a = R_U;   u_b = R_V; end
            6'd34: begin u_op = OP_ADD; u_dst = R_DET; u_a = R_DET; u_b = R_W; end
            6'd35: begin u_op = OP_CHK; end
            6'd36: begin u_op = OP_DIV; u_a = S_ONE; u_b = R_DET; end
            // T = (U*Az + V*Bz) + W*Cz while the division runs
            6'd37: begin u_op = OP_MUL; u_dst = R_T0; u_a = R_U; u_b = R_AZ; end
            6'd38: begin u_op = OP_MUL; u_dst = R_T1; u_a = R_V; u_b = R_BZ; end
            6'd39: begin u_op = OP_MUL; u_dst = R_T2; u_a = R_W; u_b = R_CZ; end
            6'd40: begin u_op = OP_ADD; u_dst = R_T3; u_a = R_T0; u_b = R_T1; end
            6'd41: begin u_op = OP_ADD; u_dst = R_T3; u_a = R_T3; u_b = R_T2; end
            // t, u, v
            6'd42: begin u_op = OP_MUL; u_dst = R_T3; u_a = R_T3; u_b = S_INV; end
            6'd43: begin u_op = OP_MUL; u_dst = R_V;  u_a = R_V;  u_b = S_INV; end
            6'd44: begin u_op = OP_MUL; u_dst = R_W;  u_a = R_W;  u_b = S_INV; end
            default: begin u_op = OP_END; end
        endcase
    end

    // ---------------------------------------------------------------- state
    // rt_tri_frame loads the record and presents the result; the program runs while busy
    wire            loading, run, start;
    wire [3:0]      widx;                // record word on offer
    reg [W-1:0]     rf_q [0:NREGS-1];
    reg [NREGS-1:0] pend_q;              // register waits for a result
    reg [W-1:0]     inv_q;
    reg             inv_valid_q;         // 1/det has arrived
    reg             res_hit_q;
    // per-ray setup
    reg [1:0]       kx_q, ky_q, kz_q;
    reg [W-1:0]     sx_q, sy_q, sz_q;
    reg [1:0]       sh_step_q;           // next shear quotient: 0 Sx, 1 Sy, 2 Sz, 3 all done
    reg             sh_busy_q;           // a shear division is in fp_div
    reg             sh_drop_q;           // ...and belongs to an abandoned ray
    reg             sh_done_q;           // Sx, Sy, Sz valid for the current ray

    // ---------------------------------------------------------------- operand read
    function [W-1:0] o_axis;
        input [1:0] k;
        begin
            case (k)
                2'd0:    o_axis = o_x_i;
                2'd1:    o_axis = o_y_i;
                default: o_axis = o_z_i;
            endcase
        end
    endfunction
    function [W-1:0] d_axis;
        input [1:0] k;
        begin
            case (k)
                2'd0:    d_axis = d_x_i;
                2'd1:    d_axis = d_y_i;
                default: d_axis = d_z_i;
            endcase
        end
    endfunction
    function [W-1:0] rd;
        input [4:0] idx;
        begin
            case (idx)
                S_SX:    rd = sx_q;
                S_SY:    rd = sy_q;
                S_SZ:    rd = sz_q;
                S_INV:   rd = inv_q;
                S_OX:    rd = o_axis(kx_q);
                S_OY:    rd = o_axis(ky_q);
                S_OZ:    rd = o_axis(kz_q);
                S_ONE:   rd = ONE;
                default: rd = ({27'd0, idx} < NREGS) ? rf_q[idx] : ZERO;
            endcase
        end
    endfunction
    function busy;                       // a register source/destination awaits its result
        input [4:0] idx;
        begin
            busy = ({27'd0, idx} < NREGS) ? pend_q[idx] : 1'b0;
        end
    endfunction

    wire [W-1:0] opa = rd(u_a);
    wire [W-1:0] opb = rd(u_b);
    wire need_sh  = (u_a == S_SX) || (u_a == S_SY) || (u_a == S_SZ)
                 || (u_b == S_SX) || (u_b == S_SY) || (u_b == S_SZ);
    wire need_inv = (u_a == S_INV) || (u_b == S_INV);
    wire srcs_ok  = !busy(u_a) && !busy(u_b) && (!need_sh || sh_done_q)
                    && (!need_inv || inv_valid_q);
    wire drained  = (pend_q == {NREGS{1'b0}});

    // ---------------------------------------------------------------- per-ray setup
    wire [1:0] kx_new, ky_new, kz_new;
    rt_shear_axes #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_axes (
        .d_x_i(d_x_i), .d_y_i(d_y_i), .d_z_i(d_z_i), .kx_o(kx_new), .ky_o(ky_new), .kz_o(kz_new)
    );

    // ---------------------------------------------------------------- units
    wire is_addsub = (u_op == OP_ADD) || (u_op == OP_SUB);
    assign add_valid_o = run && is_addsub && srcs_ok && !busy(u_dst);
    assign mul_valid_o = run && (u_op == OP_MUL) && srcs_ok && !busy(u_dst);
    wire det_div   = run && (u_op == OP_DIV) && srcs_ok && sh_done_q;
    wire sh_issue  = !sh_done_q && !sh_busy_q && !ray_start_i && (sh_step_q != 2'd3);


    assign add_a_o         = opa;
    assign add_b_o         = opb;
    assign add_sub_o       = (u_op == OP_SUB);
    assign add_tag_o       = u_dst;
    assign add_res_ready_o = 1'b1;
    assign mul_a_o         = opa;
    assign mul_b_o         = opb;
    assign mul_tag_o       = u_dst;
    assign mul_res_ready_o = 1'b1;
    // fp_div: the shear quotients (tag 1) and 1/det (tag 0); never both (det needs the shear)
    wire [W-1:0] sh_num = (sh_step_q == 2'd0) ? d_axis(kx_q)
                        : (sh_step_q == 2'd1) ? d_axis(ky_q) : ONE;
    assign div_valid_o     = det_div || sh_issue;
    assign div_a_o         = sh_issue ? sh_num : ONE;
    assign div_b_o         = sh_issue ? d_axis(kz_q) : opb;
    assign div_tag_o       = sh_issue;
    assign div_res_ready_o = 1'b1;

    wire add_fire = add_valid_o && add_ready_i;
    wire mul_fire = mul_valid_o && mul_ready_i;
    wire div_fire = det_div && div_ready_i;
    wire sh_fire  = sh_issue && div_ready_i;
    wire sh_res   = div_res_valid_i && div_res_tag_i;
    wire sh_keep  = sh_res && !sh_drop_q && !ray_start_i;

    // ---------------------------------------------------------------- checks and compare
    // x < 0 and x > 0 as ordered compares with zero (DAZ; a NaN is neither)
    function is_nan;
        input [W-2:0] x;                 // magnitude bits
        is_nan = (x[W-2:MAN_W] == {EXP_W{1'b1}}) && (x[MAN_W-1:0] != {MAN_W{1'b0}});
    endfunction
    function is_neg;
        input [W-1:0] x;
        is_neg = x[W-1] && (x[W-2:MAN_W] != {EXP_W{1'b0}}) && !is_nan(x[W-2:0]);
    endfunction
    function is_pos;
        input [W-1:0] x;
        is_pos = !x[W-1] && (x[W-2:MAN_W] != {EXP_W{1'b0}}) && !is_nan(x[W-2:0]);
    endfunction
    wire [W-1:0] e_u = rf_q[R_U], e_v = rf_q[R_V], e_w = rf_q[R_W];
    wire [W-2:0] e_det = rf_q[R_DET][W-2:0];   // only zero / NaN matter, not the sign
    wire any_neg  = is_neg(e_u) || is_neg(e_v) || is_neg(e_w);
    wire any_pos  = is_pos(e_u) || is_pos(e_v) || is_pos(e_w);
    wire det_bad  = (e_det[W-2:MAN_W] == {EXP_W{1'b0}}) || is_nan(e_det);
    wire chk_pass = !(any_neg && any_pos) && !det_bad;

    // tmin <= t < tbest and 1/det not flushed to zero
    wire t_ok;
    rt_t_range #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_t_range (
        .t_i(rf_q[R_T3]), .tmin_i(tmin_i), .tbest_i(tbest_i), .inv_i(inv_q), .ok_o(t_ok)
    );

    // ---------------------------------------------------------------- load permutation
    // word k: vertex k/3, axis k%3 -> register 3*(k/3) + role(axis), role kx=0, ky=1, kz=2
    reg [1:0] ld_vtx, ld_axis;
    always @* begin
        ld_vtx = 2'd3; ld_axis = 2'd0;
        case (widx)
            4'd0: begin ld_vtx = 2'd0; ld_axis = 2'd0; end
            4'd1: begin ld_vtx = 2'd0; ld_axis = 2'd1; end
            4'd2: begin ld_vtx = 2'd0; ld_axis = 2'd2; end
            4'd3: begin ld_vtx = 2'd1; ld_axis = 2'd0; end
            4'd4: begin ld_vtx = 2'd1; ld_axis = 2'd1; end
            4'd5: begin ld_vtx = 2'd1; ld_axis = 2'd2; end
            4'd6: begin ld_vtx = 2'd2; ld_axis = 2'd0; end
            4'd7: begin ld_vtx = 2'd2; ld_axis = 2'd1; end
            4'd8: begin ld_vtx = 2'd2; ld_axis = 2'd2; end
            default: begin ld_vtx = 2'd3; ld_axis = 2'd0; end      // the normal: dropped
        endcase
    end
    wire [1:0] ld_role = (ld_axis == kx_q) ? 2'd0 : (ld_axis == ky_q) ? 2'd1 : 2'd2;
    wire [4:0] ld_idx  = {1'b0, ld_vtx, 2'b00} - {3'b000, ld_vtx} + {3'b000, ld_role};
    wire       ld_we   = loading && word_valid_i && (ld_vtx != 2'd3);

    // ---------------------------------------------------------------- scoreboard
    reg [NREGS-1:0] pend_set, pend_clr;
    integer j;
    always @* begin
        pend_set = {NREGS{1'b0}};
        pend_clr = {NREGS{1'b0}};
        for (j = 0; j < NREGS; j = j + 1) begin
            if ((add_fire || mul_fire) && u_dst == j[4:0]) pend_set[j] = 1'b1;
            if (add_res_valid_i && add_res_tag_i == j[4:0]) pend_clr[j] = 1'b1;
            if (mul_res_valid_i && mul_res_tag_i == j[4:0]) pend_clr[j] = 1'b1;
        end
    end

    // ---------------------------------------------------------------- sequencer
    // the program ends at OP_END, or at OP_CHK when the sign / det check rejects
    wire chk_miss = (u_op == OP_CHK) && !chk_pass;
    rt_tri_frame u_frame (
        .clk(clk), .rst(rst),
        .word_valid_i(word_valid_i), .word_ready_o(loading), .widx_o(widx),
        .start_o(start), .busy_o(run),
        .done_i(run && drained && (u_op == OP_END || chk_miss)),
        .res_valid_o(res_valid_o), .res_ready_i(res_ready_i)
    );

    always @(posedge clk) begin
        if (rst) begin
            upc_q       <= 6'd0;
            pend_q      <= {NREGS{1'b0}};
            inv_valid_q <= 1'b0;
            res_hit_q   <= 1'b0;
            sh_step_q   <= 2'd0;
            sh_busy_q   <= 1'b0;
            sh_drop_q   <= 1'b0;
            sh_done_q   <= 1'b0;
        end else begin
            pend_q <= (pend_q & ~pend_clr) | pend_set;
            if (div_res_valid_i && !div_res_tag_i) inv_valid_q <= 1'b1;
            // per-ray setup
            if (sh_fire) sh_busy_q <= 1'b1;
            else if (sh_res) sh_busy_q <= 1'b0;
            if (ray_start_i) begin
                sh_step_q <= 2'd0;
                sh_done_q <= 1'b0;
                sh_drop_q <= sh_busy_q && !sh_res;
            end else begin
                if (sh_res) sh_drop_q <= 1'b0;
                if (sh_keep) begin
                    sh_step_q <= sh_step_q + 2'd1;
                    if (sh_step_q == 2'd2) sh_done_q <= 1'b1;
                end
            end
            // triangle test
            if (start) begin
                upc_q       <= 6'd0;
                inv_valid_q <= 1'b0;
            end
            if (run) begin
                if (u_op == OP_END) begin
                    if (drained) res_hit_q <= t_ok;
                end else if (u_op == OP_CHK) begin
                    if (drained) begin
                        if (chk_pass) upc_q <= upc_q + 6'd1;
                        else          res_hit_q <= 1'b0;
                    end
                end else if (add_fire || mul_fire || div_fire) begin
                    upc_q <= upc_q + 6'd1;
                end
            end
        end
    end

    always @(posedge clk) begin
        if (ray_start_i) begin
            kz_q <= kz_new;
            kx_q <= kx_new;
            ky_q <= ky_new;
        end
        if (sh_keep && sh_step_q == 2'd0) sx_q <= div_res_i;
        if (sh_keep && sh_step_q == 2'd1) sy_q <= div_res_i;
        if (sh_keep && sh_step_q == 2'd2) sz_q <= div_res_i;
        if (div_res_valid_i && !div_res_tag_i) inv_q <= div_res_i;
        if (ld_we) rf_q[ld_idx] <= word_i;
        if (add_res_valid_i) rf_q[add_res_tag_i] <= add_res_i;
        if (mul_res_valid_i) rf_q[mul_res_tag_i] <= mul_res_i;
    end

    assign word_ready_o = loading;
    assign res_hit_o    = res_hit_q;
    assign res_t_o      = rf_q[R_T3];
    assign res_u_o      = rf_q[R_V];
    assign res_v_o      = rf_q[R_W];
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
