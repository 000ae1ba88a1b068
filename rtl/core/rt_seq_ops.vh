// rt_seq_ops.vh: the operation codes of rt_seq programs (included in the body of rt_seq and
// of every unit that writes a program for it: rt_tri, rt_tri_wt).
// A program row is {op[2:0], dst[4:0], a[4:0], b[4:0]} (SEQ_ROW_W bits; see rt_seq.v).
// verilator lint_off UNUSEDPARAM
localparam integer SEQ_ROW_W = 18;
localparam [2:0] OP_ADD = 3'd0,    // dst = a + b       (adder, tag dst)
                 OP_SUB = 3'd1,    // dst = a - b       (adder, tag dst)
                 OP_MUL = 3'd2,    // dst = a * b       (multiplier, tag dst)
                 OP_DIV = 3'd3,    // a / b             (divider; the unit takes the quotient)
                 OP_CHK = 3'd4,    // wait until drained; go on if chk_i, else end (a miss)
                 OP_END = 3'd7;    // wait until drained; the program ends (done_o)
// verilator lint_on UNUSEDPARAM
