`default_nettype none
// rt_shear_axes: the axes of the watertight test's shear (golden.shear_setup), combinational.
//
// kz = the axis of the largest |d| (ordered compares in axis order: |d.x| < |d.y| picks y,
// then that one < |d.z| picks z, so ties keep the lower axis); kx = (kz+1)%3, ky = (kx+1)%3,
// swapped when d[kz] < 0 (keeps the triangles' winding). The one place the rule lives for
// rt_tri_wt (per ray) and rt_setup (rt_core_mt's ray setup).
//
// Drive: the direction d; no clock.
module rt_shear_axes #(
    parameter integer EXP_W = 8,   // float exponent bits
    parameter integer MAN_W = 23   // float fraction bits
) (
    input  wire [3*(EXP_W+MAN_W+1)-1:0] d_i,   // d.x d.y d.z, word k at [k*W +: W]
    output wire [5:0]                   k_o    // {kz, ky, kx}, two bits each
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ZERO = {W{1'b0}};

    wire [W-1:0] d_x   = d_i[0 +: W];
    wire [W-1:0] d_y   = d_i[W +: W];
    wire [W-1:0] d_z   = d_i[2*W +: W];
    wire [W-1:0] mag_x = {1'b0, d_x[W-2:0]};
    wire [W-1:0] mag_y = {1'b0, d_y[W-2:0]};
    wire [W-1:0] mag_z = {1'b0, d_z[W-2:0]};
    wire         lt_xy, lt_m_z, dkz_neg;
    wire [5:0]   unused_cmp;                            // eq and unordered: not needed
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_xy (
        .a_i(mag_x), .b_i(mag_y), .lt_o(lt_xy), .eq_o(unused_cmp[0]), .unord_o(unused_cmp[1])
    );
    wire [W-1:0] mag_m = lt_xy ? mag_y : mag_x;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_mz (
        .a_i(mag_m), .b_i(mag_z), .lt_o(lt_m_z), .eq_o(unused_cmp[2]), .unord_o(unused_cmp[3])
    );
    wire [1:0]   kz  = lt_m_z ? 2'd2 : (lt_xy ? 2'd1 : 2'd0);
    wire [W-1:0] dkz = (kz == 2'd0) ? d_x : (kz == 2'd1) ? d_y : d_z;
    fp_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c_neg (
        .a_i(dkz), .b_i(ZERO), .lt_o(dkz_neg), .eq_o(unused_cmp[4]), .unord_o(unused_cmp[5])
    );
    wire [1:0]   kx_rot = (kz == 2'd2) ? 2'd0 : kz + 2'd1;
    wire [1:0]   ky_rot = (kx_rot == 2'd2) ? 2'd0 : kx_rot + 2'd1;
    assign k_o = {kz, dkz_neg ? kx_rot : ky_rot, dkz_neg ? ky_rot : kx_rot};

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, unused_cmp};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
