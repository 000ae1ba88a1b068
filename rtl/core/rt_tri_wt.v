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
// Micro-architecture: a fixed program (PROG below) that rt_seq, the shared micro-sequencer,
// runs over this unit's register file, issuing to the adder, multiplier and divider of an
// rt_fpu on the fpu_q_o / fpu_r_i client port (rt_fpu_bus.vh; any latency, results in order
// per unit; the divider may be shared, its grant arriving as its request ready). Operations
// issue in order, at most one per cycle, as soon as their sources are written (a pending
// bit per register; results return tagged with their destination), so independent
// operations overlap in the pipelines. A check step after det
// ends a miss early (most tests), before the division.
//
// Drive: pulse ray_start_i for one cycle with the new ray already on ray_i and hold the ray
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
    // word k at [k*W +: W]: o.x o.y o.z d.x d.y d.z tmin tbest
    input  wire [8*(EXP_W+MAN_W+1)-1:0] ray_i,
    // triangle word stream, 12 words per triangle
    input  wire                   word_valid_i,
    output wire                   word_ready_o,
    input  wire [EXP_W+MAN_W:0]   word_i,
    // result stream
    output wire                   res_valid_o,
    input  wire                   res_ready_i,
    output wire [3*(EXP_W+MAN_W+1):0] res_o,     // {v, u, t, hit}; t, u, v valid on a hit
    // rt_fpu client port (rt_fpu_bus.vh): adder and multiplier (tag = destination register),
    // divider (tag 1: shear setup, 0: 1/det)
    output wire [6*(EXP_W+MAN_W+1)+17:0] fpu_q_o,
    input  wire [3*(EXP_W+MAN_W+1)+16:0] fpu_r_i
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ONE  = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    localparam [W-1:0] ZERO = {W{1'b0}};
    `include "rt_seq_ops.vh"
    `include "rt_fpu_bus.vh"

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

    // registers the program writes (their pending bits exist)
    localparam [31:0] WRITTEN = (32'd1 << NREGS) - 32'd1;

    // the results (rt_seq issues the operations and keeps the pending bits)
    wire [W-1:0] add_r    = fpu_r_i[FR_ADD_Y +: W];
    wire [4:0]   add_rtag = fpu_r_i[FR_ADD_TAG +: 5];
    wire [W-1:0] mul_r    = fpu_r_i[FR_MUL_Y +: W];
    wire [4:0]   mul_rtag = fpu_r_i[FR_MUL_TAG +: 5];
    wire         div_rdy  = fpu_r_i[FR_DIV_RDY];
    wire         div_rv   = fpu_r_i[FR_DIV_V];
    wire [W-1:0] div_r    = fpu_r_i[FR_DIV_Y +: W];
    wire         div_rtag = fpu_r_i[FR_DIV_TAG];
    // verilator lint_off UNUSEDSIGNAL
    wire unused_r = &{1'b0, fpu_r_i};    // the handshakes are rt_seq's
    // verilator lint_on UNUSEDSIGNAL

    // ---------------------------------------------------------------- the program
    // the program ends at OP_END, or at OP_CHK when the sign / det check rejects
    localparam integer NOPS = 45;
    localparam [SEQ_ROW_W*NOPS-1:0] PROG = {
        // A, B, C = vertices - o
        {OP_SUB,  R_AX,  R_AX,  S_OX },   // 0
        {OP_SUB,  R_AY,  R_AY,  S_OY },   // 1
        {OP_SUB,  R_AZ,  R_AZ,  S_OZ },   // 2
        {OP_SUB,  R_BX,  R_BX,  S_OX },   // 3
        {OP_SUB,  R_BY,  R_BY,  S_OY },   // 4
        {OP_SUB,  R_BZ,  R_BZ,  S_OZ },   // 5
        {OP_SUB,  R_CX,  R_CX,  S_OX },   // 6
        {OP_SUB,  R_CY,  R_CY,  S_OY },   // 7
        {OP_SUB,  R_CZ,  R_CZ,  S_OZ },   // 8
        // shear: Sx*P.z, Sy*P.z, then P.z <- Sz*P.z
        {OP_MUL,  R_T0,  S_SX,  R_AZ },   // 9
        {OP_MUL,  R_T1,  S_SY,  R_AZ },   // 10
        {OP_MUL,  R_T2,  S_SX,  R_BZ },   // 11
        {OP_MUL,  R_T3,  S_SY,  R_BZ },   // 12
        {OP_MUL,  R_T4,  S_SX,  R_CZ },   // 13
        {OP_MUL,  R_T5,  S_SY,  R_CZ },   // 14
        {OP_MUL,  R_AZ,  S_SZ,  R_AZ },   // 15
        {OP_MUL,  R_BZ,  S_SZ,  R_BZ },   // 16
        {OP_MUL,  R_CZ,  S_SZ,  R_CZ },   // 17
        {OP_SUB,  R_AX,  R_AX,  R_T0 },   // 18
        {OP_SUB,  R_AY,  R_AY,  R_T1 },   // 19
        {OP_SUB,  R_BX,  R_BX,  R_T2 },   // 20
        {OP_SUB,  R_BY,  R_BY,  R_T3 },   // 21
        {OP_SUB,  R_CX,  R_CX,  R_T4 },   // 22
        {OP_SUB,  R_CY,  R_CY,  R_T5 },   // 23
        // edge functions U = Cx*By - Cy*Bx, V = Ax*Cy - Ay*Cx, W = Bx*Ay - By*Ax
        {OP_MUL,  R_T0,  R_CX,  R_BY },   // 24
        {OP_MUL,  R_T1,  R_CY,  R_BX },   // 25
        {OP_MUL,  R_T2,  R_AX,  R_CY },   // 26
        {OP_MUL,  R_T3,  R_AY,  R_CX },   // 27
        {OP_MUL,  R_T4,  R_BX,  R_AY },   // 28
        {OP_MUL,  R_T5,  R_BY,  R_AX },   // 29
        {OP_SUB,  R_U,   R_T0,  R_T1 },   // 30
        {OP_SUB,  R_V,   R_T2,  R_T3 },   // 31
        {OP_SUB,  R_W,   R_T4,  R_T5 },   // 32
        // det = (U + V) + W; sign and det check; 1/det
        {OP_ADD,  R_DET, R_U,   R_V  },   // 33
        {OP_ADD,  R_DET, R_DET, R_W  },   // 34
        {OP_CHK,  5'd0,  5'd0,  5'd0 },   // 35
        {OP_DIV,  5'd0,  S_ONE, R_DET},   // 36
        // T = (U*Az + V*Bz) + W*Cz while the division runs
        {OP_MUL,  R_T0,  R_U,   R_AZ },   // 37
        {OP_MUL,  R_T1,  R_V,   R_BZ },   // 38
        {OP_MUL,  R_T2,  R_W,   R_CZ },   // 39
        {OP_ADD,  R_T3,  R_T0,  R_T1 },   // 40
        {OP_ADD,  R_T3,  R_T3,  R_T2 },   // 41
        // t, u, v
        {OP_MUL,  R_T3,  R_T3,  S_INV},   // 42
        {OP_MUL,  R_V,   R_V,   S_INV},   // 43
        {OP_MUL,  R_W,   R_W,   S_INV}    // 44
    };

    // ---------------------------------------------------------------- state
    // rt_tri_frame loads the record and presents the result; the program runs while busy
    wire            loading, start, done, miss;
    wire [3:0]      widx;                // record word on offer
    reg [W-1:0]     rf_q [0:NREGS-1];
    reg [W-1:0]     inv_q;
    reg             inv_valid_q;         // 1/det has arrived
    reg             res_hit_q;
    wire [4:0]      u_a, u_b;            // the row issuing
    // per-ray setup
    reg [1:0]       kx_q, ky_q, kz_q;
    reg [W-1:0]     sx_q, sy_q, sz_q;
    reg [1:0]       sh_step_q;           // next shear quotient: 0 Sx, 1 Sy, 2 Sz, 3 all done
    reg             sh_busy_q;           // a shear division is in fp_div
    reg             sh_drop_q;           // ...and belongs to an abandoned ray
    reg             sh_done_q;           // Sx, Sy, Sz valid for the current ray

    // ---------------------------------------------------------------- operand read
    // component k (0 x, 1 y, 2 z) of the origin or the direction
    wire [3*W-1:0] o_v = ray_i[0 +: 3*W];
    wire [3*W-1:0] d_v = ray_i[3*W +: 3*W];
    `include "rt_vec3.vh"
    function [W-1:0] rd;
        input [4:0] idx;
        begin
            case (idx)
                S_SX:    rd = sx_q;
                S_SY:    rd = sy_q;
                S_SZ:    rd = sz_q;
                S_INV:   rd = inv_q;
                S_OX:    rd = vec3_axis(o_v, kx_q);
                S_OY:    rd = vec3_axis(o_v, ky_q);
                S_OZ:    rd = vec3_axis(o_v, kz_q);
                S_ONE:   rd = ONE;
                default: rd = ({27'd0, idx} < NREGS) ? rf_q[idx] : ZERO;
            endcase
        end
    endfunction

    wire [W-1:0] opa = rd(u_a);
    wire [W-1:0] opb = rd(u_b);
    // known beside the pending bits: the shear constants once computed (the divider, for
    // 1/det, once the shear setup no longer needs it), 1/det once it has arrived
    wire [31:0] ok = {sh_done_q, 3'b111, inv_valid_q, {3{sh_done_q}}, 24'hFF_FFFF};

    // ---------------------------------------------------------------- per-ray setup
    wire [1:0] kx_new, ky_new, kz_new;
    rt_shear_axes #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_axes (
        .d_i(d_v), .k_o({kz_new, ky_new, kx_new})
    );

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
        .t_i(rf_q[R_T3]), .tmin_i(ray_i[6*W +: W]), .tbest_i(ray_i[7*W +: W]), .inv_i(inv_q), .ok_o(t_ok)
    );

    // ---------------------------------------------------------------- sequencer
    // rows issue straight from the ROM; an adder and a multiplier result per cycle
    wire [FQ_W-1:0] seq_q;
    wire            add_wb, mul_wb;
    rt_seq #(.EXP_W(EXP_W), .MAN_W(MAN_W), .NOPS(NOPS), .PROG(PROG), .WRITTEN(WRITTEN),
             .READ_STAGE(0), .WB_PORTS(2)) u_seq (
        .clk(clk), .rst(rst),
        .start_i(start), .fin_i(1'b1), .ok_i(ok), .chk_i(chk_pass),
        .run_o(), .done_o(done), .miss_o(miss), .pc_o(),
        .rd_a_o(u_a), .rd_b_o(u_b), .rd_en_o(), .iss_a_o(), .iss_b_o(),
        .opa_i(opa), .opb_i(opb), .wb_add_o(add_wb), .wb_mul_o(mul_wb),
        .fpu_q_o(seq_q), .fpu_r_i(fpu_r_i)
    );

    // fp_div: the shear quotients (tag 1) and 1/det (tag 0); never both (det needs the shear)
    wire sh_issue  = !sh_done_q && !sh_busy_q && !ray_start_i && (sh_step_q != 2'd3);
    wire [W-1:0] sh_num = (sh_step_q == 2'd0) ? vec3_axis(d_v, kx_q)
                        : (sh_step_q == 2'd1) ? vec3_axis(d_v, ky_q) : ONE;
    assign fpu_q_o = {1'b1, sh_issue, sh_issue ? vec3_axis(d_v, kz_q) : seq_q[FQ_DIV_B +: W],
                      sh_issue ? sh_num : ONE, seq_q[FQ_DIV_V] || sh_issue, seq_q[FQ_DIV_V-1:0]};

    wire sh_fire  = sh_issue && div_rdy;
    wire sh_res   = div_rv && div_rtag;
    wire sh_keep  = sh_res && !sh_drop_q && !ray_start_i;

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

    // ---------------------------------------------------------------- frame
    rt_tri_frame u_frame (
        .clk(clk), .rst(rst),
        .word_valid_i(word_valid_i), .word_ready_o(loading), .widx_o(widx),
        .start_o(start), .busy_o(),
        .done_i(done),
        .res_valid_o(res_valid_o), .res_ready_i(res_ready_i)
    );

    always @(posedge clk) begin
        if (rst) begin
            inv_valid_q <= 1'b0;
            res_hit_q   <= 1'b0;
            sh_step_q   <= 2'd0;
            sh_busy_q   <= 1'b0;
            sh_drop_q   <= 1'b0;
            sh_done_q   <= 1'b0;
        end else begin
            if (div_rv && !div_rtag) inv_valid_q <= 1'b1;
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
            if (start) inv_valid_q <= 1'b0;
            if (done)  res_hit_q   <= !miss && t_ok;
        end
    end

    always @(posedge clk) begin
        if (ray_start_i) begin
            kz_q <= kz_new;
            kx_q <= kx_new;
            ky_q <= ky_new;
        end
        if (sh_keep && sh_step_q == 2'd0) sx_q <= div_r;
        if (sh_keep && sh_step_q == 2'd1) sy_q <= div_r;
        if (sh_keep && sh_step_q == 2'd2) sz_q <= div_r;
        if (div_rv && !div_rtag) inv_q <= div_r;
        if (ld_we) rf_q[ld_idx] <= word_i;
        if (add_wb) rf_q[add_rtag] <= add_r;
        if (mul_wb) rf_q[mul_rtag] <= mul_r;
    end

    assign word_ready_o = loading;
    assign res_o        = {rf_q[R_W], rf_q[R_V], rf_q[R_T3], res_hit_q};
    // verilator lint_off UNUSEDSIGNAL
    wire unused_seq = &{1'b0, seq_q[FQ_W-1:FQ_DIV_V+1]};   // its divider operands, tag
    // verilator lint_on UNUSEDSIGNAL
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
