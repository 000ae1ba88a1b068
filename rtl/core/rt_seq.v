`default_nettype none
// rt_seq: the micro-sequencer of the sequenced units (rt_tri, rt_tri_wt; the next programs
// over the shared FP units): program ROM, pending bits, in-order issue to an rt_fpu's adder,
// multiplier and divider, write-back control.
//
// The program is a parameter: NOPS rows {op, dst, a, b} (rt_seq_ops.vh), row 0 in the top
// bits of PROG (written as a concatenation, first row first), then an implied OP_END. Register
// numbers are 5 bits; which of them are registers the program writes (a pending bit each,
// WRITTEN) and which are record words or read-only sources is the unit's business: it owns the
// register file and the sources, and tells the sequencer through ok_i which numbers hold their
// value (a record word loaded, 1/det arrived), beside the pending bits.
//
// A row issues in order, at most one per cycle, as soon as both operands are known (ok_i and
// no pending bit) and, for an add / sub / mul, its destination has no result outstanding; its
// pending bit is set when it issues and cleared when the result tagged with it is written back,
// so independent rows overlap in the pipelines. OP_DIV issues a / b to the divider (the unit
// takes the quotient: rt_seq keeps no pending bit for it, the unit's ok_i says when it is
// there). OP_CHK and OP_END wait until nothing is in flight: OP_CHK then goes on if chk_i and
// ends the program (done_o with miss_o) if not; OP_END ends it (done_o).
// READ_STAGE 0: the row under the program counter issues straight to the units (operands
// read combinationally at rd_a_o / rd_b_o); 1: a two-stage read -> issue pipeline, the row is
// read (rd_en_o, for a register file in block RAM) one cycle before it issues from registers
// (iss_a_o / iss_b_o), and the next row is read while it waits for its unit.
// WB_PORTS 2: an adder and a multiplier result write back in the same cycle (two write ports;
// both result streams always ready); 1: one per cycle, the adder's first (the multiplier
// result waits in its unit). wb_add_o / wb_mul_o say which results the unit writes this cycle
// (data and register: fpu_r_i's adder / multiplier result fields).
//
// Drive: pulse start_i to run the program from row 0 (from the next cycle); hold fin_i high
// when the program may end (e.g. its record is loaded). done_o pulses in the cycle the program
// ends (the unit loads its result registers); run_o is high from the cycle after start_i to
// the cycle of done_o. opa_i / opb_i are the issuing row's operand values (READ_STAGE 0:
// a = rd_a_o, b = rd_b_o, combinational; 1: iss_a_o / iss_b_o and what was read at rd_en_o).
// fpu_q_o / fpu_r_i are an rt_fpu client port (rt_fpu_bus.vh; any latency, any stalls,
// results in order per unit). The unit takes the results from fpu_r_i itself (the register
// file is its own) and may take over the divider's request fields while rt_seq issues no
// OP_DIV (rt_tri_wt's shear setup shares the divider).
module rt_seq #(
    parameter integer EXP_W      = 8,    // float exponent bits
    parameter integer MAN_W      = 23,   // float fraction bits
    parameter integer NOPS       = 1,    // program rows (1..63)
    parameter [18*NOPS-1:0] PROG = {18*NOPS{1'b1}},  // rows, row 0 first (at the top)
    parameter [31:0] WRITTEN     = 32'hFFFF_FFFF,    // registers with a pending bit
    parameter integer READ_STAGE = 0,    // 0: issue from the ROM row; 1: read, then issue
    parameter integer WB_PORTS   = 2     // results written back per cycle (1, 2)
) (
    input  wire                   clk,
    input  wire                   rst,
    // program control
    input  wire                   start_i,      // run from row 0 (next cycle)
    input  wire                   fin_i,        // the program may end
    input  wire [31:0]            ok_i,         // register / source number holds its value
    input  wire                   chk_i,        // OP_CHK: go on
    output wire                   run_o,        // the program is running
    output wire                   done_o,       // the program ends this cycle
    output wire                   miss_o,       // ...at a failed OP_CHK
    output wire [5:0]             pc_o,         // the row under the program counter
    // operand read
    output wire [4:0]             rd_a_o,       // the row being read
    output wire [4:0]             rd_b_o,
    output wire                   rd_en_o,      // ...is read this cycle (it moves on)
    output wire [4:0]             iss_a_o,      // the row issuing (READ_STAGE 0: = rd_*)
    output wire [4:0]             iss_b_o,
    input  wire [EXP_W+MAN_W:0]   opa_i,        // its operands
    input  wire [EXP_W+MAN_W:0]   opb_i,
    // write-back: the results the unit writes this cycle
    output wire                   wb_add_o,
    output wire                   wb_mul_o,
    // rt_fpu client port (rt_fpu_bus.vh): adder, multiplier (tag = destination register),
    // divider (tag 0, result always taken)
    output wire [6*(EXP_W+MAN_W+1)+17:0] fpu_q_o,
    input  wire [3*(EXP_W+MAN_W+1)+16:0] fpu_r_i
);
    localparam integer W = 1 + EXP_W + MAN_W;
    `include "rt_seq_ops.vh"
    `include "rt_fpu_bus.vh"

    wire       add_rdy  = fpu_r_i[FR_ADD_RDY];
    wire       add_rv   = fpu_r_i[FR_ADD_V];
    wire [4:0] add_rtag = fpu_r_i[FR_ADD_TAG +: 5];
    wire       mul_rdy  = fpu_r_i[FR_MUL_RDY];
    wire       mul_rv   = fpu_r_i[FR_MUL_V];
    wire [4:0] mul_rtag = fpu_r_i[FR_MUL_TAG +: 5];
    wire       div_rdy  = fpu_r_i[FR_DIV_RDY];
    // verilator lint_off UNUSEDSIGNAL
    wire unused_r = &{1'b0, fpu_r_i};     // results and the divider's are the unit's
    // verilator lint_on UNUSEDSIGNAL

    generate
        if (NOPS < 1 || NOPS > 63 || (READ_STAGE != 0 && READ_STAGE != 1)
            || (WB_PORTS != 1 && WB_PORTS != 2)) begin : g_bad_param
            rtunit_param_error_rt_seq_params u_err();
        end
    endgenerate

    // ---------------------------------------------------------------- program ROM
    reg  [5:0] pc_q;
    reg        run_q;
    reg [31:0] pend_q;               // a result is outstanding, per register
    function [SEQ_ROW_W-1:0] row_at;     // row pc of the program, OP_END past its end
        input [5:0] pc;
        integer r;
        begin
            row_at = {OP_END, 15'd0};
            for (r = 0; r < NOPS; r = r + 1)
                if (pc == r[5:0]) row_at = PROG[SEQ_ROW_W*(NOPS-1-r) +: SEQ_ROW_W];
        end
    endfunction
    wire [SEQ_ROW_W-1:0] row = row_at(pc_q);
    wire [2:0] u_op  = row[17:15];
    wire [4:0] u_dst = row[14:10];
    wire [4:0] u_a   = row[9:5];
    wire [4:0] u_b   = row[4:0];

    // an operand is known: the unit says it holds its value and no result is outstanding
    wire known_a = ok_i[u_a] && !pend_q[u_a];
    wire known_b = ok_i[u_b] && !pend_q[u_b];
    wire u_wr    = (u_op == OP_ADD) || (u_op == OP_SUB) || (u_op == OP_MUL);
    wire u_go    = known_a && known_b && !(u_wr && pend_q[u_dst]);
    wire u_wait  = (u_op == OP_CHK) || (u_op == OP_END);   // wait until drained
    wire drained = (pend_q == 32'd0);

    // ---------------------------------------------------------------- issue
    wire       issue;                // the row under pc moves on (read or issued)
    wire       idle;                 // nothing between the read and the units
    wire [2:0] i_op;                 // the operation issuing (OP_END: none)
    wire [4:0] i_dst;
    wire       add_v = (i_op == OP_ADD) || (i_op == OP_SUB);
    wire       mul_v = (i_op == OP_MUL);
    wire       div_v = (i_op == OP_DIV);
    generate
        if (READ_STAGE == 1) begin : g_read
            reg       i_valid_q;
            reg [2:0] i_op_q;
            reg [4:0] i_dst_q, i_a_q, i_b_q;
            wire i_fire = i_valid_q && ((((i_op_q == OP_ADD) || (i_op_q == OP_SUB)) && add_rdy)
                                        || ((i_op_q == OP_MUL) && mul_rdy)
                                        || ((i_op_q == OP_DIV) && div_rdy));
            assign issue = run_q && !u_wait && u_go && (!i_valid_q || i_fire);
            assign idle  = !i_valid_q;
            always @(posedge clk) begin
                if (rst)         i_valid_q <= 1'b0;
                else if (issue)  i_valid_q <= 1'b1;
                else if (i_fire) i_valid_q <= 1'b0;
                if (issue) begin
                    i_op_q  <= u_op;
                    i_dst_q <= u_dst;
                    i_a_q   <= u_a;
                    i_b_q   <= u_b;
                end
            end
            assign i_op    = i_valid_q ? i_op_q : OP_END;
            assign i_dst   = i_dst_q;
            assign iss_a_o = i_a_q;
            assign iss_b_o = i_b_q;
        end else begin : g_direct
            wire go = run_q && u_go;
            assign i_op    = go ? u_op : OP_END;
            assign i_dst   = u_dst;
            assign issue   = (add_v && add_rdy) || (mul_v && mul_rdy)
                             || (div_v && div_rdy);
            assign idle    = 1'b1;
            assign iss_a_o = u_a;
            assign iss_b_o = u_b;
        end
    endgenerate

    // ---------------------------------------------------------------- write back
    assign wb_add_o = add_rv;
    assign wb_mul_o = mul_rv && (WB_PORTS == 2 || !add_rv);
    assign fpu_q_o  = fq_pack(add_v, opa_i, opb_i, i_op == OP_SUB, i_dst, 1'b1,
                              mul_v, opa_i, opb_i, i_dst, (WB_PORTS == 2) || !add_rv,
                              div_v, opa_i, opb_i, 1'b0, 1'b1);

    // ---------------------------------------------------------------- program counter
    wire at_wait = run_q && u_wait && idle && drained;
    wire chk_go  = at_wait && (u_op == OP_CHK) && chk_i;
    assign miss_o  = at_wait && (u_op == OP_CHK) && !chk_i;
    assign done_o  = fin_i && at_wait && ((u_op == OP_END) || !chk_i);
    assign run_o   = run_q;
    assign pc_o    = pc_q;
    assign rd_a_o  = u_a;
    assign rd_b_o  = u_b;
    assign rd_en_o = issue;

    // pending bits: set when a writing row issues, cleared by its result (never both: a
    // pending destination waits)
    wire [31:0] pend_set = ((issue && u_wr) ? 32'd1 : 32'd0) << u_dst;
    wire [31:0] pend_clr = ((wb_add_o ? 32'd1 : 32'd0) << add_rtag)
                         | ((wb_mul_o ? 32'd1 : 32'd0) << mul_rtag);

    always @(posedge clk) begin
        if (rst) begin
            run_q  <= 1'b0;
            pc_q   <= 6'd0;
            pend_q <= 32'd0;
        end else begin
            if (start_i) begin
                run_q <= 1'b1;
                pc_q  <= 6'd0;
            end
            if (done_o) run_q <= 1'b0;
            if (issue || chk_go) pc_q <= pc_q + 6'd1;
            pend_q <= ((pend_q & ~pend_clr) | pend_set) & WRITTEN;
        end
    end
endmodule
`default_nettype wire
