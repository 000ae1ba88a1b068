// rt_fset_bus.vh: the packed client port of an rt_fset (the frame unit's FP units), in the
// body of a client (rt_raygen, rt_shade), of rt_fset itself, or of whoever connects them
// (rt_frame, the testbenches).
//
// UNITS units, unit u in the order FS_ADD, FS_MUL, FS_DIV, FS_SQRT (a client of UNITS = 2
// has the adder and the multiplier only). Each unit has a valid/ready request stream
// (operands, a TAG_W-bit tag) and a valid/ready result stream (result, the tag unchanged);
// the buses hold them field by field, unit u at position u of every field (bit u, or bits
// [u*W +: W], [u*TAG_W +: TAG_W]), low field first:
//   request  fq  = {tag[UNITS*TAG_W], res_ready[UNITS], sub[UNITS], b[UNITS*W], a[UNITS*W],
//                   valid[UNITS]}                          (UNITS*(2*W + 3 + TAG_W) bits)
//   response fr  = {res_tag[UNITS*TAG_W], res[UNITS*W], res_valid[UNITS], ready[UNITS]}
//                                                          (UNITS*(W + 2 + TAG_W) bits)
// sub is the adder's (a - b); the others' sub and the root's b are ignored.
// verilator lint_off UNUSEDPARAM
localparam integer FS_ADD  = 0;
localparam integer FS_MUL  = 1;
localparam integer FS_DIV  = 2;
localparam integer FS_SQRT = 3;
// verilator lint_on UNUSEDPARAM
