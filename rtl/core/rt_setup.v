`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// verilator lint_off PINCONNECTEMPTY
// (unused outputs of the comparators are left open on purpose)
// rt_setup: ray setup of rt_core_mt, one division per cycle on a pipelined divider.
//
// Takes a ray (the rt_core ray stream record) with the context id it was given and returns,
// in order, the ray's per-ray constants with that id:
//   - the validity check of rt_core's S_CHECK: invalid (HIT_FLAG_INVALID, no traversal) when
//     an origin or direction component is NaN or infinite (exponent field all ones), the
//     direction is zero (every exponent field zero: DAZ), or !(tmin <= tmax) (an fp_cmp:
//     tmax < tmin or an unordered pair);
//   - inv_a = 1 / d_a for a in x, y, z (fp_div_pipe: fp_div's semantics, 1/(+-0) = +-inf);
//   - watertight (INTERSECTOR = ISECT_WATERTIGHT): kz = axis of the largest |d| (ordered
//     compares in axis order, ties keep the lower axis), kx = (kz+1)%3, ky = (kx+1)%3,
//     swapped when d_kz < 0; Sx = d_kx / d_kz, Sy = d_ky / d_kz (Sz = 1/d_kz is inv_kz, the
//     same division) - golden.shear_setup.
// A valid ray issues NDIV divisions (3, watertight 5) on consecutive cycles the divider
// takes them; an invalid ray issues one (its quotient is ignored) so that it keeps its
// place in the order. The quotients of a ray are collected into the output register; the
// divider's tag carries the context, the step and the ray's kx, ky, kz and invalid bit.
//
// Drive: in_* is a valid/ready stream (in_ready_o is high on the cycle the ray's last
// division is issued); out_* a valid/ready stream whose fields are stable while out_valid_o
// is high. busy_o is high on every cycle a division is issued (utilization).
module rt_setup #(
    parameter integer EXP_W       = 8,
    parameter integer MAN_W       = 23,
    parameter integer CW          = 5,   // context id bits
    parameter integer DIV_ROWS    = 1,   // fp_div_pipe quotient bits per stage
    parameter integer INTERSECTOR = 1,   // ISECT_MT or ISECT_WATERTIGHT
    parameter integer RAY_W       = `RT_RAY_W  // ray record bits (RAY_BYTES * 8)
) (
    input  wire                 clk,
    input  wire                 rst,
    input  wire                 in_valid_i,
    output wire                 in_ready_o,
    input  wire [RAY_W-1:0]     ray_i,
    input  wire [CW-1:0]        ctx_i,
    output wire                 out_valid_o,
    input  wire                 out_ready_i,
    output wire [CW-1:0]        ctx_o,
    output wire                 invalid_o,
    output wire [EXP_W+MAN_W:0] inv_x_o,
    output wire [EXP_W+MAN_W:0] inv_y_o,
    output wire [EXP_W+MAN_W:0] inv_z_o,
    output wire [1:0]           kx_o,
    output wire [1:0]           ky_o,
    output wire [1:0]           kz_o,
    output wire [EXP_W+MAN_W:0] sx_o,
    output wire [EXP_W+MAN_W:0] sy_o,
    output wire                 busy_o
);
    `include "rt_protocol.vh"

    localparam integer W     = 1 + EXP_W + MAN_W;
    localparam integer IS_WT = {24'd0, ISECT_WATERTIGHT};
    localparam integer IS_MT = {24'd0, ISECT_MT};
    localparam integer NDIV  = (INTERSECTOR == IS_WT) ? 5 : 3;
    localparam [2:0]   LAST  = NDIV[2:0] - 3'd1;
    localparam integer TW    = CW + 1 + 6 + 3;           // ctx, invalid, k's, step
    localparam [W-1:0] ONE   = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};

    fp_check #(.EXP_W(EXP_W), .MAN_W(MAN_W), .EXP_MAX(8), .MAN_MAX(23),
               .COUNTS_OK(DIV_ROWS >= 1)) u_check ();
    generate
        if (INTERSECTOR != IS_MT && INTERSECTOR != IS_WT) begin : g_bad_isect
            rtunit_param_error_rt_setup_unknown_intersector u_err();
        end
        if (CW < 1 || RAY_W != RAY_BYTES * 8) begin : g_bad_w
            rtunit_param_error_rt_setup_widths u_err();
        end
    endgenerate

    // ---------------------------------------------------------------- the offered ray
    wire [W-1:0] d0 = ray_i[8*RAY_OFF_DX +: W];
    wire [W-1:0] d1 = ray_i[8*RAY_OFF_DY +: W];
    wire [W-1:0] d2 = ray_i[8*RAY_OFF_DZ +: W];
    wire [W-1:0] tmin = ray_i[8*RAY_OFF_TMIN +: W];
    wire [W-1:0] tmax = ray_i[8*RAY_OFF_TMAX +: W];

    wire comp_bad, tmax_lt_tmin, t_unord;
    rt_ray_check #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ray_check (.ray_i(ray_i), .bad_o(comp_bad));
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmp_t (
        .a_i(tmax), .b_i(tmin), .lt_o(tmax_lt_tmin), .eq_o(), .unord_o(t_unord)
    );
    wire bad = comp_bad || tmax_lt_tmin || t_unord;

    // shear axes (golden.shear_setup)
    wire [1:0] kx, ky, kz;
    rt_shear_axes #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_axes (
        .d_i({d2, d1, d0}), .k_o({kz, ky, kx})
    );
    `include "rt_vec3.vh"
    wire [W-1:0] dkz = vec3_axis({d2, d1, d0}, kz);

    // ---------------------------------------------------------------- issue
    reg  [2:0]   step_q;                       // division of the offered ray being issued
    wire [2:0]   last_step = bad ? 3'd0 : LAST;
    reg  [W-1:0] div_a, div_b;
    always @* begin
        case (step_q)
            3'd0:    begin div_a = ONE; div_b = d0; end
            3'd1:    begin div_a = ONE; div_b = d1; end
            3'd2:    begin div_a = ONE; div_b = d2; end
            3'd3:    begin div_a = vec3_axis({d2, d1, d0}, kx); div_b = dkz; end
            default: begin div_a = vec3_axis({d2, d1, d0}, ky); div_b = dkz; end
        endcase
    end
    wire div_ready;
    wire issue = in_valid_i && div_ready;
    assign in_ready_o = div_ready && (step_q == last_step);
    assign busy_o     = issue;
    always @(posedge clk) begin
        if (rst)                           step_q <= 3'd0;
        else if (issue && step_q == last_step) step_q <= 3'd0;
        else if (issue)                    step_q <= step_q + 3'd1;
    end

    // ---------------------------------------------------------------- divider
    wire          q_valid, q_ready;
    wire [W-1:0]  q;
    wire [TW-1:0] q_tag;
    fp_div_pipe #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ROWS(DIV_ROWS), .TAG_W(TW)) u_div (
        .clk(clk), .rst(rst),
        .in_valid_i(issue), .in_ready_o(div_ready), .a_i(div_a), .b_i(div_b),
        .tag_i({ctx_i, bad, kz, ky, kx, step_q}),
        .out_valid_o(q_valid), .out_ready_i(q_ready), .y_o(q), .tag_o(q_tag)
    );

    // ---------------------------------------------------------------- collect
    wire [2:0] q_step = q_tag[2:0];
    wire       q_bad  = q_tag[9];
    wire       q_last = q_bad || (q_step == LAST);
    reg        out_valid_q;
    reg [W-1:0] res_q [0:4];
    reg [TW-1:0] out_tag_q;
    assign q_ready = !out_valid_q || out_ready_i;
    always @(posedge clk) begin
        if (rst) begin
            out_valid_q <= 1'b0;
        end else begin
            if (q_valid && q_ready && q_last) out_valid_q <= 1'b1;
            else if (out_ready_i)             out_valid_q <= 1'b0;
        end
        if (q_valid && q_ready) begin
            res_q[q_step] <= q;
            if (q_last) out_tag_q <= q_tag;
        end
    end
    assign out_valid_o = out_valid_q;
    assign ctx_o       = out_tag_q[TW-1 -: CW];
    assign invalid_o   = out_tag_q[9];
    assign kz_o        = out_tag_q[8:7];
    assign ky_o        = out_tag_q[6:5];
    assign kx_o        = out_tag_q[4:3];
    assign inv_x_o     = res_q[0];
    assign inv_y_o     = res_q[1];
    assign inv_z_o     = res_q[2];
    assign sx_o        = res_q[3];
    assign sy_o        = res_q[4];

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, ray_i, out_tag_q};
    // verilator lint_on UNUSEDSIGNAL
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
