// rt_fpu_port.vh: rt_fpu's own packed port, in the body of rt_fpu, of a client wired straight
// to one (rt_raygen, rt_shade), and of whoever connects them (rt_core, rt_frame, the
// testbenches). (rt_fpu_bus.vh is the other bus: the client port of rt_core's shared units.)
//
// UNITS units, unit u in the order FP_ADD, FP_MUL, FP_DIV, FP_SQRT (UNITS = 2: the adder and
// the multiplier; 3: and the divider; 4: and the square root). Each unit has a valid/ready
// request stream (operands, a tag) and a valid/ready result stream (result, the tag
// unchanged); the buses hold them field by field, low field first, unit u at position u of
// every field (bit u, bits [u*W +: W]):
//   request  fq = {tag, res_ready[UNITS], sub[UNITS], b[UNITS*W], a[UNITS*W], valid[UNITS]}
//   response fr = {res_tag, res[UNITS*W], res_valid[UNITS], ready[UNITS]}
// with the tags {root, divider, multiplier, adder}: TAG_W bits for the adder and the
// multiplier, DTAG_W for the divider and the root. sub is the adder's (a - b); the other
// units' sub and the root's b are ignored.
// verilator lint_off UNUSEDPARAM
localparam integer FP_ADD  = 0;
localparam integer FP_MUL  = 1;
localparam integer FP_DIV  = 2;
localparam integer FP_SQRT = 3;
// verilator lint_on UNUSEDPARAM
