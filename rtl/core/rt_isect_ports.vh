// rt_isect_ports.vh: the port list of rt_core's sequential triangle tests, one definition for
// the two interchangeable intersectors (rt_tri, Moller-Trumbore; rt_tri_wt, watertight;
// rt_core instantiates either on the same wires). The module declares EXP_W and MAN_W as
// parameters and includes this file as its ANSI port list.
//
// ray_start_i: a one-cycle pulse when a new ray is on ray_i (rt_tri_wt starts its per-ray
// shear setup; rt_tri needs none and ignores it); ray_i holds until the next pulse except
// tbest, which narrows between tests. The record's 12 float words arrive on the word stream,
// one result per record leaves on the result stream; the FP operations go out on the rt_fpu
// client port (rt_fpu_bus.vh).
    input  wire                   clk,
    input  wire                   rst,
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
    // divider
    output wire [6*(EXP_W+MAN_W+1)+17:0] fpu_q_o,
    input  wire [3*(EXP_W+MAN_W+1)+16:0] fpu_r_i
