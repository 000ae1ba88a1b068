`default_nettype none
// rt_raygen: the frame unit's pinhole camera ray generator (docs/frame.md "RAYGEN").
//
// Takes a request (pixel index y*W+x, its x and y, the sample number and a tag naming the
// path context that asked) and returns, with the tag, the direction of the camera ray of that
// sample:
//   h   = pcg(pixel + pcg(sample + pcg(seed)))              (integer hash, 3 cycles a pcg)
//   jx  = (2 * (h >> (32-J)) + 1) * 2^-(J+1)                 J = min(16, MAN_W), exact
//   jy  = (2 * ((h & 0xFFFF) >> (16-J)) + 1) * 2^-(J+1)     (0.5 each without jitter_i)
//   sx  = fx + (jx - 0.5);  sy = fy + (jy - 0.5)             fx, fy = x, y as floats, exact
//   d_k = (c00_k + sx * du_k) + sy * dv_k
// with the rounded adds and multiplies of the fp_add / fp_mul of an rt_fpu (UNITS = 2) on the
// fq_o / fr_i client port (rt_fpu_port.vh: any latency, any stalls). The golden model is
// rtunit.model.frame (the RAYGEN program; raygen()), bit for bit.
//
// The float operations are a 16-entry program issued in order by a small sequencer with a
// pending bit per register (the scheme of rt_tri): an operation issues when neither its
// operands nor its destination are pending; a result's tag is its destination register. Both
// units' results are written in the cycle they arrive (flip-flop registers, two write ports),
// so the result ready outputs are always high. One request at a time: the next request is
// taken in the cycle the ray leaves.
//
// Config inputs (seed_i, jitter_i, the camera vectors) must be stable while requests run.
module rt_raygen #(
    parameter integer EXP_W = 8,    // float exponent bits
    parameter integer MAN_W = 23,   // float fraction bits
    parameter integer X_W   = 10,   // pixel x / y bits ([frame_caps] max_width 1024,
    parameter integer Y_W   = 12,   //   max_height 4096; each at most MAN_W + 1: exact floats)
    parameter integer TAG_W = 5     // request tag bits (path context id)
) (
    input  wire                   clk,
    input  wire                   rst,
    // frame configuration
    input  wire [31:0]            seed_i,
    input  wire                   jitter_i,
    input  wire [EXP_W+MAN_W:0]   c00_x_i,
    input  wire [EXP_W+MAN_W:0]   c00_y_i,
    input  wire [EXP_W+MAN_W:0]   c00_z_i,
    input  wire [EXP_W+MAN_W:0]   du_x_i,
    input  wire [EXP_W+MAN_W:0]   du_y_i,
    input  wire [EXP_W+MAN_W:0]   du_z_i,
    input  wire [EXP_W+MAN_W:0]   dv_x_i,
    input  wire [EXP_W+MAN_W:0]   dv_y_i,
    input  wire [EXP_W+MAN_W:0]   dv_z_i,
    // requests
    input  wire                   req_valid_i,
    output wire                   req_ready_o,
    input  wire [31:0]            req_pix_i,
    input  wire [X_W-1:0]         req_x_i,
    input  wire [Y_W-1:0]         req_y_i,
    input  wire [15:0]            req_sample_i,
    input  wire [TAG_W-1:0]       req_tag_i,
    // rays (directions; the origin is the eye, tmin 0, tmax inf)
    output wire                   ray_valid_o,
    input  wire                   ray_ready_i,
    output wire [EXP_W+MAN_W:0]   ray_d_x_o,
    output wire [EXP_W+MAN_W:0]   ray_d_y_o,
    output wire [EXP_W+MAN_W:0]   ray_d_z_o,
    output wire [TAG_W-1:0]       ray_tag_o,
    // adder and multiplier: an rt_fpu client port (rt_fpu_port.vh, UNITS = 2; tag =
    // destination register, 4 bits)
    output wire [2*(2*(EXP_W+MAN_W+1)+3+4)-1:0] fq_o,
    input  wire [2*(EXP_W+MAN_W+1+2+4)-1:0]     fr_i
);
    `include "rt_protocol.vh"

    localparam integer XW = X_W;
    localparam integer YW = Y_W;
    localparam integer W  = 1 + EXP_W + MAN_W;
    `include "rt_fpu_port.vh"
    localparam integer BIAS = (1 << (EXP_W - 1)) - 1;
    localparam integer J  = (MAN_W < 16) ? MAN_W : 16;
    localparam [W-1:0] HALF = {1'b0, 1'b0, {(EXP_W-2){1'b1}}, 1'b0, {MAN_W{1'b0}}};

    generate
        if (XW > MAN_W + 1 || YW > MAN_W + 1 || XW > 17 || YW > 17
            || (1 << XW) > 2 * FRAME_MAX_WIDTH || (1 << YW) > 2 * FRAME_MAX_HEIGHT) begin : g_bad_xy
            rtunit_param_error_rt_raygen_xy_not_exact u_err();
        end
        if (EXP_W < 5) begin : g_bad_exp
            rtunit_param_error_rt_raygen_exp_w u_err();   // 2^-(J+1) must be a normal
        end
    endgenerate

    // ---------------------------------------------------------------- the hash
    // pcg in three registered steps (its two 32x32 constant multiplies in different cycles):
    // v -> s = v * 747796405 + 2891336453 -> w = ((s >> (s[31:28] + 4)) ^ s) * 277803737
    // -> pcg = (w >> 22) ^ w (the xor-shift on the way out, into the next input's add)
    function [31:0] pcg_lcg(input [31:0] v);
        pcg_lcg = v * 32'd747796405 + 32'd2891336453;
    endfunction
    function [31:0] pcg_rxs_m(input [31:0] s);
        pcg_rxs_m = ((s >> (s[31:28] + 5'd4)) ^ s) * 32'd277803737;
    endfunction

    function [W-1:0] itof(input [16:0] v, input integer scale);
        integer p, k;
        // verilator lint_off UNUSEDSIGNAL
        reg [31:0] e;                  // the low EXP_W bits are the field
        reg [MAN_W+16:0] sh;           // the low MAN_W bits are the fraction
        // verilator lint_on UNUSEDSIGNAL
        begin
            p = 0;
            for (k = 0; k < 17; k = k + 1) if (v[k]) p = k;
            sh = {{MAN_W{1'b0}}, v} << (MAN_W - p);
            e = BIAS + p - scale;
            itof = (v == 17'd0) ? {W{1'b0}} : {1'b0, e[EXP_W-1:0], sh[MAN_W-1:0]};
        end
    endfunction

    // the last pcg's output (valid from the cycle after its third step)
    wire [31:0] h   = (hw_q >> 22) ^ hw_q;
    wire [15:0] mx  = h[31:16] >> (16 - J);         // top J bits of each half
    wire [15:0] my  = h[15:0] >> (16 - J);
    wire [16:0] jxq = {mx, 1'b1};                    // 2m + 1
    wire [16:0] jyq = {my, 1'b1};

    // ---------------------------------------------------------------- registers
    // 0 jx, 1 jy, 2 fx, 3 fy, 4 tx/sx, 5 ty/sy, 6 c_z, 8..10 d, 11..13 a/b, 14, 15 c_x, c_y
    localparam [3:0] R_JX = 4'd0, R_JY = 4'd1, R_FX = 4'd2, R_FY = 4'd3, R_SX = 4'd4,
                     R_SY = 4'd5, R_CZ = 4'd6, R_DX = 4'd8, R_DY = 4'd9, R_DZ = 4'd10,
                     R_AX = 4'd11, R_AY = 4'd12, R_AZ = 4'd13, R_CX = 4'd14, R_CY = 4'd15;
    // sources beyond the registers
    localparam [4:0] S_HALF = 5'd16, S_DUX = 5'd17, S_DUY = 5'd18, S_DUZ = 5'd19,
                     S_DVX = 5'd20, S_DVY = 5'd21, S_DVZ = 5'd22,
                     S_C0X = 5'd23, S_C0Y = 5'd24, S_C0Z = 5'd25;
    localparam [1:0] OP_ADD = 2'd0, OP_SUB = 2'd1, OP_MUL = 2'd2, OP_END = 2'd3;

    reg [W-1:0]     rf_q [0:15];
    reg [15:0]      pend_q;
    reg [4:0]       upc_q;
    reg [1:0]       st_q;            // 0 idle, 1 hash, 2 run, 3 ray out
    reg [1:0]       hstep_q;         // pcg number (3: the hash is done)
    reg [1:0]       hsub_q;          // its step: 0 input, 1 LCG, 2 permutation
    reg [31:0]      hin_q, hs_q, hw_q;
    reg [31:0]      pix_q;
    reg [15:0]      smp_q;
    reg [XW-1:0]    x_q;
    reg [YW-1:0]    y_q;
    reg [TAG_W-1:0] tag_q;

    localparam [1:0] ST_IDLE = 2'd0, ST_HASH = 2'd1, ST_RUN = 2'd2, ST_OUT = 2'd3;

    // The program (docs/frame.md RAYGEN, rtunit.model.frame PROGRAMS["RAYGEN"], in its order).
    reg [1:0] u_op;
    reg [3:0] u_dst;
    reg [4:0] u_a, u_b;
    always @* begin
        u_op = OP_END; u_dst = 4'd0; u_a = 5'd0; u_b = 5'd0;
        case (upc_q)
            5'd0:  begin u_op = OP_SUB; u_dst = R_SX; u_a = {1'b0, R_JX}; u_b = S_HALF; end
            5'd1:  begin u_op = OP_ADD; u_dst = R_SX; u_a = {1'b0, R_FX}; u_b = {1'b0, R_SX}; end
            5'd2:  begin u_op = OP_SUB; u_dst = R_SY; u_a = {1'b0, R_JY}; u_b = S_HALF; end
            5'd3:  begin u_op = OP_ADD; u_dst = R_SY; u_a = {1'b0, R_FY}; u_b = {1'b0, R_SY}; end
            5'd4:  begin u_op = OP_MUL; u_dst = R_AX; u_a = {1'b0, R_SX}; u_b = S_DUX; end
            5'd5:  begin u_op = OP_MUL; u_dst = R_AY; u_a = {1'b0, R_SX}; u_b = S_DUY; end
            5'd6:  begin u_op = OP_MUL; u_dst = R_AZ; u_a = {1'b0, R_SX}; u_b = S_DUZ; end
            5'd7:  begin u_op = OP_MUL; u_dst = R_CX; u_a = {1'b0, R_SY}; u_b = S_DVX; end
            5'd8:  begin u_op = OP_MUL; u_dst = R_CY; u_a = {1'b0, R_SY}; u_b = S_DVY; end
            5'd9:  begin u_op = OP_MUL; u_dst = R_CZ; u_a = {1'b0, R_SY}; u_b = S_DVZ; end
            5'd10: begin u_op = OP_ADD; u_dst = R_AX; u_a = S_C0X; u_b = {1'b0, R_AX}; end
            5'd11: begin u_op = OP_ADD; u_dst = R_AY; u_a = S_C0Y; u_b = {1'b0, R_AY}; end
            5'd12: begin u_op = OP_ADD; u_dst = R_AZ; u_a = S_C0Z; u_b = {1'b0, R_AZ}; end
            5'd13: begin u_op = OP_ADD; u_dst = R_DX; u_a = {1'b0, R_AX}; u_b = {1'b0, R_CX}; end
            5'd14: begin u_op = OP_ADD; u_dst = R_DY; u_a = {1'b0, R_AY}; u_b = {1'b0, R_CY}; end
            5'd15: begin u_op = OP_ADD; u_dst = R_DZ; u_a = {1'b0, R_AZ}; u_b = {1'b0, R_CZ}; end
            default: u_op = OP_END;
        endcase
    end

    function [W-1:0] src(input [4:0] s);
        begin
            case (s)
                S_HALF: src = HALF;
                S_DUX:  src = du_x_i;
                S_DUY:  src = du_y_i;
                S_DUZ:  src = du_z_i;
                S_DVX:  src = dv_x_i;
                S_DVY:  src = dv_y_i;
                S_DVZ:  src = dv_z_i;
                S_C0X:  src = c00_x_i;
                S_C0Y:  src = c00_y_i;
                S_C0Z:  src = c00_z_i;
                default: src = rf_q[s[3:0]];
            endcase
        end
    endfunction

    function busy(input [4:0] s, input [15:0] pend);
        busy = !s[4] && pend[s[3:0]];
    endfunction

    // the FP units' responses (rt_fpu_port.vh: unit u at position u of every field)
    wire [1:0]     f_rdy, f_rv;
    wire [2*W-1:0] f_y;
    wire [7:0]     f_tag;
    assign {f_tag, f_y, f_rv, f_rdy} = fr_i;

    wire run     = st_q == ST_RUN && u_op != OP_END;
    wire ready_op = !busy(u_a, pend_q) && !busy(u_b, pend_q) && !pend_q[u_dst];
    wire is_add  = u_op == OP_ADD || u_op == OP_SUB;
    wire want_add  = run && ready_op && is_add;
    wire want_mul  = run && ready_op && u_op == OP_MUL;
    wire issue_add = want_add && f_rdy[FP_ADD];
    wire issue_mul = want_mul && f_rdy[FP_MUL];

    // both results are written in the cycle they arrive: result readies always high
    assign fq_o = {{2{u_dst}}, 2'b11, 1'b0, u_op == OP_SUB, {2{src(u_b)}}, {2{src(u_a)}},
                   want_mul, want_add};

    assign req_ready_o = st_q == ST_IDLE;
    assign ray_valid_o = st_q == ST_OUT;
    assign ray_d_x_o = rf_q[R_DX];
    assign ray_d_y_o = rf_q[R_DY];
    assign ray_d_z_o = rf_q[R_DZ];
    assign ray_tag_o = tag_q;

    // pending bits: set at issue, cleared at write-back (a register is never both at once:
    // an operation waits while its destination is pending)
    reg [15:0] pend_d;
    always @* begin
        pend_d = pend_q;
        if (f_rv[FP_ADD]) pend_d[f_tag[FP_ADD*4 +: 4]] = 1'b0;
        if (f_rv[FP_MUL]) pend_d[f_tag[FP_MUL*4 +: 4]] = 1'b0;
        if (issue_add || issue_mul) pend_d[u_dst] = 1'b1;
    end

    wire [31:0] hash_in = (hstep_q == 2'd0) ? seed_i
                        : (hstep_q == 2'd1) ? {16'd0, smp_q} + h
                        : pix_q + h;

    always @(posedge clk) begin
        if (rst) begin
            st_q <= ST_IDLE;
            pend_q <= 16'd0;
            upc_q <= 5'd0;
            hstep_q <= 2'd0;
            hsub_q <= 2'd0;
        end else begin
            pend_q <= pend_d;
            if (f_rv[FP_ADD]) rf_q[f_tag[FP_ADD*4 +: 4]] <= f_y[FP_ADD*W +: W];
            if (f_rv[FP_MUL]) rf_q[f_tag[FP_MUL*4 +: 4]] <= f_y[FP_MUL*W +: W];
            case (st_q)
                ST_IDLE: if (req_valid_i) begin
                    pix_q <= req_pix_i;
                    smp_q <= req_sample_i;
                    x_q <= req_x_i;
                    y_q <= req_y_i;
                    tag_q <= req_tag_i;
                    hstep_q <= 2'd0;
                    hsub_q <= 2'd0;
                    st_q <= ST_HASH;
                end
                ST_HASH: begin
                    if (hstep_q != 2'd3) begin
                        case (hsub_q)
                            2'd0:    hin_q <= hash_in;
                            2'd1:    hs_q  <= pcg_lcg(hin_q);
                            default: hw_q  <= pcg_rxs_m(hs_q);
                        endcase
                        hsub_q <= (hsub_q == 2'd2) ? 2'd0 : hsub_q + 2'd1;
                        if (hsub_q == 2'd2) hstep_q <= hstep_q + 2'd1;
                    end else begin                  // h holds the hash: load the inputs
                        rf_q[R_JX] <= jitter_i ? itof(jxq, J + 1) : HALF;
                        rf_q[R_JY] <= jitter_i ? itof(jyq, J + 1) : HALF;
                        rf_q[R_FX] <= itof({{(17-XW){1'b0}}, x_q}, 0);
                        rf_q[R_FY] <= itof({{(17-YW){1'b0}}, y_q}, 0);
                        upc_q <= 5'd0;
                        st_q <= ST_RUN;
                    end
                end
                ST_RUN: begin
                    if (issue_add || issue_mul) upc_q <= upc_q + 5'd1;
                    if (u_op == OP_END && pend_q == 16'd0) st_q <= ST_OUT;
                end
                default: if (ray_ready_i) st_q <= ST_IDLE;   // ST_OUT
            endcase
        end
    end
endmodule
