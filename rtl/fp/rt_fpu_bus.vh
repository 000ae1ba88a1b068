// rt_fpu_bus.vh: the packed client port of the shared FP units (rt_fpu), in the body of a
// client (rt_box, rt_seq, rt_tri, rt_tri_wt) or of whoever connects clients to an rt_fpu
// (rt_core). Needs W (float width, 1 + EXP_W + MAN_W) declared before the include.
//
// A client has two ports: the request bus fpu_q_o [FQ_W-1:0] (declared
// [6*(EXP_W+MAN_W+1)+17:0]) and the response bus fpu_r_i [FR_W-1:0] (declared
// [3*(EXP_W+MAN_W+1)+16:0]). Fields, bit offsets from 0 (each a valid/ready stream of rt_fpu,
// see rt_fpu.v; tags are the adder's / multiplier's 5 bits, the divider's 1):
//   request:  adder      valid, a, b, sub, tag, result ready
//             multiplier valid, a, b, tag, result ready
//             divider    valid, a, b, tag, result ready
//   response: adder      ready, result valid, result, result tag
//             multiplier ready, result valid, result, result tag
//             divider    ready, result valid, result, result tag
// fq_pack / fr_pack build the buses from the fields in this order.
// verilator lint_off UNUSEDPARAM
localparam integer FQ_ADD_V   = 0;
localparam integer FQ_ADD_A   = 1;
localparam integer FQ_ADD_B   = 1 + W;
localparam integer FQ_ADD_SUB = 1 + 2 * W;
localparam integer FQ_ADD_TAG = 2 + 2 * W;
localparam integer FQ_ADD_RR  = 7 + 2 * W;
localparam integer FQ_MUL_V   = 8 + 2 * W;
localparam integer FQ_MUL_A   = 9 + 2 * W;
localparam integer FQ_MUL_B   = 9 + 3 * W;
localparam integer FQ_MUL_TAG = 9 + 4 * W;
localparam integer FQ_MUL_RR  = 14 + 4 * W;
localparam integer FQ_DIV_V   = 15 + 4 * W;
localparam integer FQ_DIV_A   = 16 + 4 * W;
localparam integer FQ_DIV_B   = 16 + 5 * W;
localparam integer FQ_DIV_TAG = 16 + 6 * W;
localparam integer FQ_DIV_RR  = 17 + 6 * W;
localparam integer FQ_W       = 18 + 6 * W;
localparam integer FR_ADD_RDY = 0;
localparam integer FR_ADD_V   = 1;
localparam integer FR_ADD_Y   = 2;
localparam integer FR_ADD_TAG = 2 + W;
localparam integer FR_MUL_RDY = 7 + W;
localparam integer FR_MUL_V   = 8 + W;
localparam integer FR_MUL_Y   = 9 + W;
localparam integer FR_MUL_TAG = 9 + 2 * W;
localparam integer FR_DIV_RDY = 14 + 2 * W;
localparam integer FR_DIV_V   = 15 + 2 * W;
localparam integer FR_DIV_Y   = 16 + 2 * W;
localparam integer FR_DIV_TAG = 16 + 3 * W;
localparam integer FR_W       = 17 + 3 * W;
// verilator lint_on UNUSEDPARAM

// verilator lint_off UNUSEDSIGNAL
function [FQ_W-1:0] fq_pack;
    input         add_v;
    input [W-1:0] add_a, add_b;
    input         add_sub;
    input [4:0]   add_tag;
    input         add_rr, mul_v;
    input [W-1:0] mul_a, mul_b;
    input [4:0]   mul_tag;
    input         mul_rr, div_v;
    input [W-1:0] div_a, div_b;
    input         div_tag, div_rr;
    fq_pack = {div_rr, div_tag, div_b, div_a, div_v, mul_rr, mul_tag, mul_b, mul_a, mul_v,
               add_rr, add_tag, add_sub, add_b, add_a, add_v};
endfunction
function [FR_W-1:0] fr_pack;
    input         add_rdy, add_v;
    input [W-1:0] add_y;
    input [4:0]   add_tag;
    input         mul_rdy, mul_v;
    input [W-1:0] mul_y;
    input [4:0]   mul_tag;
    input         div_rdy, div_v;
    input [W-1:0] div_y;
    input         div_tag;
    fr_pack = {div_tag, div_y, div_v, div_rdy, mul_tag, mul_y, mul_v, mul_rdy,
               add_tag, add_y, add_v, add_rdy};
endfunction
// verilator lint_on UNUSEDSIGNAL
