// rt_tri_pipe_ports.vh: the port list of the pipelined triangle tests, one definition for the
// two interchangeable units (rt_tri_pipe, Moller-Trumbore; rt_tri_wt_pipe, watertight;
// rt_core_mt instantiates either on the same wires). The module declares EXP_W, MAN_W and
// TAG_W as parameters and includes this file as its ANSI port list.
//
// A test (the ray, the record, a tag) enters with in_valid_i / in_ready_o, one per cycle at
// most (per FOLD cycles when folded); its result leaves in order with out_valid_o /
// out_ready_i, the tag unchanged. t < tbest is not tested: the caller applies it at retire.
    input  wire                     clk,
    input  wire                     rst,
    // triangle + ray in
    input  wire                     in_valid_i,
    output wire                     in_ready_o,
    // word k at [k*W +: W]: o.x o.y o.z, then d (rt_tri_pipe) or the shear constants Sx Sy
    // Sz (rt_tri_wt_pipe), then tmin
    input  wire [7*(EXP_W+MAN_W+1)-1:0] ray_i,
    input  wire [5:0]               k_i,          // rt_tri_wt_pipe's axes {kz, ky, kx}
    // the record's 12 float words, word k at [k*W +: W]: p0 e1 e2 n (rt_tri_pipe) or
    // p0 p1 p2 n (rt_tri_wt_pipe; n unused)
    input  wire [12*(EXP_W+MAN_W+1)-1:0] rec_i,
    input  wire [TAG_W-1:0]         tag_i,
    // result out
    output wire                     out_valid_o,
    input  wire                     out_ready_i,
    // {v, u, t, hit}: hit = ok && tmin <= t (t < tbest not tested)
    output wire [3*(EXP_W+MAN_W+1):0] res_o,
    output wire [TAG_W-1:0]         tag_o
