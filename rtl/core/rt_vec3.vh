// rt_vec3.vh: component k of a 3-vector of floats, one definition for the units that pick a
// ray's component by axis number (rt_box: the slab axis; rt_tri_wt, rt_tri_wt_pipe and
// rt_setup: the watertight test's kx, ky, kz). Include it in the body of the module once W
// (1 + EXP_W + MAN_W) is declared.
//
// vec3_axis(v, k): v holds x, y, z at [k*W +: W]; k = 0, 1, 2 (3 reads z).
function [W-1:0] vec3_axis;
    input [3*W-1:0] v;
    input [1:0]     k;
    vec3_axis = (k == 2'd0) ? v[0 +: W] : (k == 2'd1) ? v[W +: W] : v[2*W +: W];
endfunction
