`default_nettype none
// verilator lint_off PINCONNECTEMPTY
// (unused outputs of the comparators are left open on purpose)
// rt_tri: Moller-Trumbore ray/triangle test on a stored (p0, e1, e2, n) record.
//
// A small micro-sequencer runs a fixed program (the ROM below) over a register file and
// issues its operations in order to the pipelined adder and multiplier (and the divider) of
// an rt_fpu connected to the add_* / mul_* / div_* ports (any latency, any stalls). An
// operation issues as soon as its operands are known, while earlier ones are still in flight:
// every register written by the program has a pending bit (set when an operation that
// writes it reads its operands, cleared when its result comes back; the result's tag is the
// destination register), a record register is known once its word is loaded, 1/det once the
// divider has answered; an operation waits only for a pending operand or destination. The
// program starts with the first record word, so c = p0 - o and the cross product overlap
// the rest of the load. The arithmetic is exactly docs/architecture.md "Triangle test":
//   c = p0 - o; r = c x d; det = d.n; tn = c.n; un = e2.r; vn = -(e1.r)
//   inv = 1/det; t = tn*inv; u = un*inv; v = vn*inv
//   hit = det != 0 && det not NaN && inv != 0 && u >= -tau && v >= -tau && u+v <= 1+tau
//         && t >= tmin && t < tbest
// with dot products associated as (a0*b0 + a1*b1) + a2*b2 and the edge tolerance
// tau = EDGE_TOL * 2^-MAN_W (rt_mt_edge, golden.mt_edge_tol: the barycentrics' rounding
// differs between the two triangles of a shared edge; exact bounds left rays through it that
// both reject). Only the order in which the operations run differs from a one-at-a-time
// sequence, not their operands, so the results are bit-identical.
//
// Drive: hold the ray inputs stable from the first word to the result. Send the 12 float
// words of a triangle record (p0.xyz e1.xyz e2.xyz n.xyz) on the word stream; the result
// stream then presents hit/t/u/v once (t, u, v are meaningful when hit). word_ready_o is high
// only while the unit is loading (a word is taken in every cycle it is offered, whatever the
// arithmetic does), so a new triangle may start as soon as the result is taken.
//
// Register file: two banks, the record words as loaded and the registers the program writes
// (one result per cycle: an adder result first, a multiplier result waits in its unit), so
// results write back while the record loads. RF_STYLE 0 = flip-flops; 1 = block RAM, each
// bank two RAMs (one per operand, written together; saves about 500 logic cells on an
// iCE40). Both read the operands into registers one cycle before the operation issues (a
// two-stage read -> issue pipeline). With style 1 the four registers the final compare and
// the result read (t, u, v, u+v) are mirrored in flip-flops.
module rt_tri #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits
    parameter integer RF_STYLE   = 0,   // register file: 0 flip-flops, 1 block RAM
    parameter integer EDGE_TOL   = 16   // edge tolerance in ulps of 1 (a power of two)
) (
    input  wire                   clk,
    input  wire                   rst,
    // ray, stable during a test
    input  wire [EXP_W+MAN_W:0]   o_x_i,
    input  wire [EXP_W+MAN_W:0]   o_y_i,
    input  wire [EXP_W+MAN_W:0]   o_z_i,
    input  wire [EXP_W+MAN_W:0]   d_x_i,
    input  wire [EXP_W+MAN_W:0]   d_y_i,
    input  wire [EXP_W+MAN_W:0]   d_z_i,
    input  wire [EXP_W+MAN_W:0]   tmin_i,
    input  wire [EXP_W+MAN_W:0]   tbest_i,
    // triangle word stream, 12 words per triangle
    input  wire                   word_valid_i,
    output wire                   word_ready_o,
    input  wire [EXP_W+MAN_W:0]   word_i,
    // result stream
    output wire                   res_valid_o,
    input  wire                   res_ready_i,
    output wire                   res_hit_o,
    output wire [EXP_W+MAN_W:0]   res_t_o,
    output wire [EXP_W+MAN_W:0]   res_u_o,
    output wire [EXP_W+MAN_W:0]   res_v_o,
    // rt_fpu adder and multiplier (tag = destination register) and divider (one at a time)
    output wire                   add_valid_o,
    input  wire                   add_ready_i,
    output wire [EXP_W+MAN_W:0]   add_a_o,
    output wire [EXP_W+MAN_W:0]   add_b_o,
    output wire                   add_sub_o,
    output wire [4:0]             add_tag_o,
    input  wire                   add_res_valid_i,
    output wire                   add_res_ready_o,
    input  wire [EXP_W+MAN_W:0]   add_res_i,
    input  wire [4:0]             add_res_tag_i,
    output wire                   mul_valid_o,
    input  wire                   mul_ready_i,
    output wire [EXP_W+MAN_W:0]   mul_a_o,
    output wire [EXP_W+MAN_W:0]   mul_b_o,
    output wire [4:0]             mul_tag_o,
    input  wire                   mul_res_valid_i,
    output wire                   mul_res_ready_o,
    input  wire [EXP_W+MAN_W:0]   mul_res_i,
    input  wire [4:0]             mul_res_tag_i,
    output wire                   div_valid_o,
    input  wire                   div_ready_i,
    output wire [EXP_W+MAN_W:0]   div_a_o,
    output wire [EXP_W+MAN_W:0]   div_b_o,
    output wire                   div_tag_o,
    input  wire                   div_res_valid_i,
    output wire                   div_res_ready_o,
    input  wire [EXP_W+MAN_W:0]   div_res_i,
    input  wire                   div_res_tag_i
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ONE = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};

    // ---------------------------------------------------------------- register names
    // 0..11 are loaded from the record (c overwrites p0); 12..20 and 29..31 are written by
    // the program; 21..28 are read-only sources outside the register file.
    localparam [4:0] R_CX = 5'd0,  R_CY = 5'd1,  R_CZ = 5'd2;
    localparam [4:0] R_E1X = 5'd3, R_E1Y = 5'd4, R_E1Z = 5'd5;
    localparam [4:0] R_E2X = 5'd6, R_E2Y = 5'd7, R_E2Z = 5'd8;
    localparam [4:0] R_NX = 5'd9,  R_NY = 5'd10, R_NZ = 5'd11;
    localparam [4:0] R_RX = 5'd12, R_RY = 5'd13, R_RZ = 5'd14;
    localparam [4:0] R_T1 = 5'd15, R_T2 = 5'd16;
    localparam [4:0] R_TN = 5'd17, R_UN = 5'd18, R_VN = 5'd19;   // later t, u, v
    localparam [4:0] R_S  = 5'd20;                               // a temporary, then u + v
    localparam [4:0] R_DET = 5'd29, R_T3 = 5'd30, R_T4 = 5'd31;
    localparam [4:0] NREC_5 = 5'd12;                             // registers loaded
    // read-only sources
    localparam [4:0] S_INV = 5'd21;
    localparam [4:0] S_OX = 5'd22, S_OY = 5'd23, S_OZ = 5'd24;
    localparam [4:0] S_DX = 5'd25, S_DY = 5'd26, S_DZ = 5'd27;
    localparam [4:0] S_ONE = 5'd28;
    // registers the program writes (their pending bits exist)
    localparam [31:0] WRITTEN = 32'hE01F_F007;

    // ---------------------------------------------------------------- micro-ops
    localparam [2:0] OP_ADD = 3'd0, OP_SUB = 3'd1, OP_MUL = 3'd2, OP_DIV = 3'd3,
                     OP_ADDN = 3'd4, OP_END = 3'd7;

    reg [5:0]  upc_q;
    reg [2:0]  u_op;
    reg [4:0]  u_dst, u_a, u_b;

    // Ordered so that independent work fills the units' latency (issue is in order, one
    // operation per cycle at best): det's products as soon as n is loaded, the cross product,
    // the two edge dot products, 1/det as soon as det is back, tn = c.n (only t needs it) and
    // the scaling by 1/det last. No register is written again before the program has read it
    // (the destination check in rd_fire only guards edits). Every add into R_DET latches
    // det_ok; the last one is det. The one add into R_VN (ADDN) is negated on its way back.
    always @* begin
        u_op = OP_END; u_dst = 5'd0; u_a = 5'd0; u_b = 5'd0;
        case (upc_q)
            // c = p0 - o
            6'd0:  begin u_op = OP_SUB;  u_dst = R_CX;  u_a = R_CX;  u_b = S_OX;  end
            6'd1:  begin u_op = OP_SUB;  u_dst = R_CY;  u_a = R_CY;  u_b = S_OY;  end
            6'd2:  begin u_op = OP_SUB;  u_dst = R_CZ;  u_a = R_CZ;  u_b = S_OZ;  end
            // the cross product r = c x d (rx = cy*dz - cz*dy, ry = cz*dx - cx*dz,
            // rz = cx*dy - cy*dx) and det = (dx*nx + dy*ny) + dz*nz as soon as n is in
            6'd3:  begin u_op = OP_MUL;  u_dst = R_T1;  u_a = R_CY;  u_b = S_DZ;  end
            6'd4:  begin u_op = OP_MUL;  u_dst = R_T2;  u_a = R_CZ;  u_b = S_DY;  end
            6'd5:  begin u_op = OP_MUL;  u_dst = R_UN;  u_a = R_CZ;  u_b = S_DX;  end
            6'd6:  begin u_op = OP_MUL;  u_dst = R_S;   u_a = R_CX;  u_b = S_DZ;  end
            6'd7:  begin u_op = OP_MUL;  u_dst = R_DET; u_a = S_DX;  u_b = R_NX;  end
            6'd8:  begin u_op = OP_MUL;  u_dst = R_VN;  u_a = S_DY;  u_b = R_NY;  end
            6'd9:  begin u_op = OP_MUL;  u_dst = R_TN;  u_a = S_DZ;  u_b = R_NZ;  end
            6'd10: begin u_op = OP_MUL;  u_dst = R_T3;  u_a = R_CX;  u_b = S_DY;  end
            6'd11: begin u_op = OP_MUL;  u_dst = R_T4;  u_a = R_CY;  u_b = S_DX;  end
            6'd12: begin u_op = OP_SUB;  u_dst = R_RX;  u_a = R_T1;  u_b = R_T2;  end
            6'd13: begin u_op = OP_SUB;  u_dst = R_RY;  u_a = R_UN;  u_b = R_S;   end
            6'd14: begin u_op = OP_ADD;  u_dst = R_DET; u_a = R_DET; u_b = R_VN;  end
            6'd15: begin u_op = OP_SUB;  u_dst = R_RZ;  u_a = R_T3;  u_b = R_T4;  end
            // un = e2.r, vn = -(e1.r) (partial sums in R_UN, R_S), 1/det, tn = c.n
            6'd16: begin u_op = OP_MUL;  u_dst = R_UN;  u_a = R_E2X; u_b = R_RX;  end
            6'd17: begin u_op = OP_MUL;  u_dst = R_S;   u_a = R_E1X; u_b = R_RX;  end
            6'd18: begin u_op = OP_ADD;  u_dst = R_DET; u_a = R_DET; u_b = R_TN;  end
            6'd19: begin u_op = OP_MUL;  u_dst = R_T2;  u_a = R_E2Y; u_b = R_RY;  end
            6'd20: begin u_op = OP_MUL;  u_dst = R_T3;  u_a = R_E1Y; u_b = R_RY;  end
            6'd21: begin u_op = OP_MUL;  u_dst = R_T4;  u_a = R_E2Z; u_b = R_RZ;  end
            6'd22: begin u_op = OP_DIV;  u_dst = R_DET; u_a = S_ONE; u_b = R_DET; end
            6'd23: begin u_op = OP_MUL;  u_dst = R_VN;  u_a = R_E1Z; u_b = R_RZ;  end
            6'd24: begin u_op = OP_ADD;  u_dst = R_UN;  u_a = R_UN;  u_b = R_T2;  end
            6'd25: begin u_op = OP_ADD;  u_dst = R_S;   u_a = R_S;   u_b = R_T3;  end
            6'd26: begin u_op = OP_MUL;  u_dst = R_TN;  u_a = R_CX;  u_b = R_NX;  end
            6'd27: begin u_op = OP_MUL;  u_dst = R_T1;  u_a = R_CY;  u_b = R_NY;  end
            6'd28: begin u_op = OP_MUL;  u_dst = R_T2;  u_a = R_CZ;  u_b = R_NZ;  end
            6'd29: begin u_op = OP_ADD;  u_dst = R_UN;  u_a = R_UN;  u_b = R_T4;  end
            6'd30: begin u_op = OP_ADDN; u_dst = R_VN;  u_a = R_S;   u_b = R_VN;  end
            6'd31: begin u_op = OP_ADD;  u_dst = R_TN;  u_a = R_TN;  u_b = R_T1;  end
            // u, v, t, u + v
            6'd32: begin u_op = OP_MUL;  u_dst = R_UN;  u_a = R_UN;  u_b = S_INV; end
            6'd33: begin u_op = OP_MUL;  u_dst = R_VN;  u_a = R_VN;  u_b = S_INV; end
            6'd34: begin u_op = OP_ADD;  u_dst = R_TN;  u_a = R_TN;  u_b = R_T2;  end
            6'd35: begin u_op = OP_ADD;  u_dst = R_S;   u_a = R_UN;  u_b = R_VN;  end
            6'd36: begin u_op = OP_MUL;  u_dst = R_TN;  u_a = R_TN;  u_b = S_INV; end
            default: begin u_op = OP_END; end
        endcase
    end

    // ---------------------------------------------------------------- state
    // rt_tri_frame loads the record and presents the result; the program runs from the
    // first record word (run_q) until done
    wire        loading, busy;
    wire [3:0]  widx;                // record word on offer
    wire        load_we = loading && word_valid_i;          // a record word is taken
    wire        first   = load_we && (widx == 4'd0);
    reg         run_q;
    reg  [31:0] pend_q;              // result outstanding, per register
    reg  [W-1:0] inv_q;
    reg         inv_valid_q;         // 1/det has arrived
    reg         det_ok_q;
    reg         res_hit_q;
    // issue stage: the operation whose operands were read last cycle
    reg         i_valid_q;
    reg  [2:0]  i_op_q;
    reg  [4:0]  i_dst_q, i_a_q, i_b_q;
    // verilator lint_off UNUSEDSIGNAL
    reg         i_ra_q, i_rb_q;      // the operands come from the record bank (RF_STYLE 1)
    // verilator lint_on UNUSEDSIGNAL

    function is_src;                 // a read-only source, not a register
        input [4:0] idx;
        begin
            is_src = (idx >= S_INV) && (idx <= S_ONE);
        end
    endfunction

    function [W-1:0] rd;
        input [4:0] idx;
        begin
            case (idx)
                S_INV:   rd = inv_q;
                S_OX:    rd = o_x_i;
                S_OY:    rd = o_y_i;
                S_OZ:    rd = o_z_i;
                S_DX:    rd = d_x_i;
                S_DY:    rd = d_y_i;
                S_DZ:    rd = d_z_i;
                S_ONE:   rd = ONE;
                default: rd = {W{1'b0}};
            endcase
        end
    endfunction

    // Two banks: the record words as loaded (0..11) and the registers the program writes
    // (c over p0's numbers 0..2, 12..20, 29..31). An operand 3..11 is a record word, 0..2 is
    // p0 in the first three operations (c = p0 - o, operand a) and c after them.
    function in_rec;
        input [4:0] idx;
        input       p0;
        begin
            in_rec = (idx < NREC_5) && (idx > R_CZ || p0);
        end
    endfunction

    // an operand is known: its record word loaded, no result outstanding, 1/det arrived
    function known;
        input [4:0] idx;
        input       rec;
        begin
            if (rec)                  known = !loading || {1'b0, idx[3:0]} < {1'b0, widx};
            else if (idx == S_INV)    known = inv_valid_q;
            else if (is_src(idx))     known = 1'b1;
            else                      known = !pend_q[idx];
        end
    endfunction
    wire u_ra = in_rec(u_a, upc_q < 6'd3);
    wire u_rb = in_rec(u_b, 1'b0);

    // ---------------------------------------------------------------- issue
    wire u_wr   = (u_op != OP_DIV) && (u_op != OP_END);
    wire i_add  = (i_op_q == OP_ADD) || (i_op_q == OP_SUB) || (i_op_q == OP_ADDN);
    wire i_mul  = (i_op_q == OP_MUL);
    wire i_div  = (i_op_q == OP_DIV);
    wire i_fire = i_valid_q && ((i_add && add_ready_i) || (i_mul && mul_ready_i)
                                || (i_div && div_ready_i));
    wire rd_fire = run_q && (u_op != OP_END) && known(u_a, u_ra) && known(u_b, u_rb)
                   && !(u_wr && pend_q[u_dst]) && (!i_valid_q || i_fire);
    wire done    = run_q && busy && (u_op == OP_END) && !i_valid_q && (pend_q == 32'd0);

    // ---------------------------------------------------------------- write back
    // the record bank takes the record words; the other bank one result per cycle, an
    // adder result first, then a multiplier result
    wire         add_wb   = add_res_valid_i;
    wire         mul_wb   = mul_res_valid_i && !add_res_valid_i;
    wire         rf_we    = add_wb || mul_wb;
    wire [4:0]   rf_waddr = add_res_valid_i ? add_res_tag_i : mul_res_tag_i;
    wire [W-1:0] add_y    = (add_res_tag_i == R_VN) ? {~add_res_i[W-1], add_res_i[W-2:0]}
                                                    : add_res_i;
    wire [W-1:0] rf_wdata = add_res_valid_i ? add_y : mul_res_i;
    assign add_res_ready_o = 1'b1;
    assign mul_res_ready_o = !add_res_valid_i;
    assign div_res_ready_o = 1'b1;

    // ---------------------------------------------------------------- register file
    wire [W-1:0] rf_a, rf_b;         // operands read for the issue stage
    wire [W-1:0] rf_tn, rf_un, rf_vn, rf_s;
    generate
        if (RF_STYLE == 1) begin : g_rf_ram
            (* ram_style = "block" *) reg [W-1:0] ram_a [0:31];
            (* ram_style = "block" *) reg [W-1:0] ram_b [0:31];
            (* ram_style = "block" *) reg [W-1:0] rec_a [0:15];
            (* ram_style = "block" *) reg [W-1:0] rec_b [0:15];
            reg [W-1:0] qa_q, qb_q, qra_q, qrb_q, tn_q, un_q, vn_q, s_q;
            always @(posedge clk) begin
                if (rf_we) begin
                    ram_a[rf_waddr] <= rf_wdata;
                    ram_b[rf_waddr] <= rf_wdata;
                end
                if (load_we) begin
                    rec_a[widx] <= word_i;
                    rec_b[widx] <= word_i;
                end
                if (rd_fire) begin
                    qa_q  <= ram_a[u_a];
                    qb_q  <= ram_b[u_b];
                    qra_q <= rec_a[u_a[3:0]];
                    qrb_q <= rec_b[u_b[3:0]];
                end
                if (rf_we && rf_waddr == R_TN) tn_q <= rf_wdata;
                if (rf_we && rf_waddr == R_UN) un_q <= rf_wdata;
                if (rf_we && rf_waddr == R_VN) vn_q <= rf_wdata;
                if (rf_we && rf_waddr == R_S)  s_q  <= rf_wdata;
            end
            assign rf_a  = i_ra_q ? qra_q : qa_q;
            assign rf_b  = i_rb_q ? qrb_q : qb_q;
            assign rf_tn = tn_q;
            assign rf_un = un_q;
            assign rf_vn = vn_q;
            assign rf_s  = s_q;
        end else begin : g_rf_ff
            reg [W-1:0] rf_q [0:31];
            reg [W-1:0] rec_q [0:15];
            reg [W-1:0] qa_q, qb_q;
            always @(posedge clk) begin
                if (rf_we) rf_q[rf_waddr] <= rf_wdata;
                if (load_we) rec_q[widx] <= word_i;
                if (rd_fire) begin
                    qa_q <= u_ra ? rec_q[u_a[3:0]] : rf_q[u_a];
                    qb_q <= u_rb ? rec_q[u_b[3:0]] : rf_q[u_b];
                end
            end
            assign rf_a  = qa_q;
            assign rf_b  = qb_q;
            assign rf_tn = rf_q[R_TN];
            assign rf_un = rf_q[R_UN];
            assign rf_vn = rf_q[R_VN];
            assign rf_s  = rf_q[R_S];
        end
        if (RF_STYLE != 0 && RF_STYLE != 1) begin : g_bad_rf
            rtunit_param_error_rt_tri_rf_style u_err();
        end
    endgenerate

    wire [W-1:0] opa = is_src(i_a_q) ? rd(i_a_q) : rf_a;
    wire [W-1:0] opb = is_src(i_b_q) ? rd(i_b_q) : rf_b;

    // ---------------------------------------------------------------- units
    assign add_valid_o = i_valid_q && i_add;
    assign add_a_o     = opa;
    assign add_b_o     = opb;
    assign add_sub_o   = (i_op_q == OP_SUB);
    assign add_tag_o   = i_dst_q;
    assign mul_valid_o = i_valid_q && i_mul;
    assign mul_a_o     = opa;
    assign mul_b_o     = opb;
    assign mul_tag_o   = i_dst_q;
    assign div_valid_o = i_valid_q && i_div;
    assign div_a_o     = opa;
    assign div_b_o     = opb;
    assign div_tag_o   = 1'b0;
    // verilator lint_off UNUSEDSIGNAL
    wire unused_tags = &{1'b0, div_res_tag_i};
    // verilator lint_on UNUSEDSIGNAL

    // det tests on the raw adder output
    wire det_zero = (add_res_i[W-2:MAN_W] == {EXP_W{1'b0}});
    wire det_nan  = (add_res_i[W-2:MAN_W] == {EXP_W{1'b1}})
                    && (add_res_i[MAN_W-1:0] != {MAN_W{1'b0}});

    // ---------------------------------------------------------------- final compare
    // edge tests (rt_mt_edge), then tmin <= t < tbest with 1/det not flushed (rt_t_range)
    wire edges_ok, t_ok;
    rt_mt_edge #(.EXP_W(EXP_W), .MAN_W(MAN_W), .EDGE_TOL(EDGE_TOL)) u_edge (
        .u_i(rf_un), .v_i(rf_vn), .s_i(rf_s), .inside_o(edges_ok)
    );
    rt_t_range #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_t_range (
        .t_i(rf_tn), .tmin_i(tmin_i), .tbest_i(tbest_i), .inv_i(inv_q), .ok_o(t_ok)
    );
    wire hit_now = det_ok_q && edges_ok && t_ok;

    // ---------------------------------------------------------------- sequencer
    rt_tri_frame u_frame (
        .clk(clk), .rst(rst),
        .word_valid_i(word_valid_i), .word_ready_o(loading), .widx_o(widx),
        .start_o(), .busy_o(busy), .done_i(done),
        .res_valid_o(res_valid_o), .res_ready_i(res_ready_i)
    );

    always @(posedge clk) begin
        if (rst) begin
            run_q       <= 1'b0;
            upc_q       <= 6'd0;
            pend_q      <= 32'd0;
            i_valid_q   <= 1'b0;
            inv_valid_q <= 1'b0;
            det_ok_q    <= 1'b0;
            res_hit_q   <= 1'b0;
        end else begin
            if (div_res_valid_i) inv_valid_q <= 1'b1;
            if (first) begin
                run_q       <= 1'b1;
                upc_q       <= 6'd0;
                inv_valid_q <= 1'b0;
            end
            if (done) begin
                run_q     <= 1'b0;
                res_hit_q <= hit_now;
            end
            // pending bits: cleared by a result, set when an operation that writes the
            // register reads its operands (never both: a pending destination waits)
            pend_q <= ((pend_q & ~(((add_wb || mul_wb) ? 32'd1 : 32'd0) << rf_waddr))
                       | (((rd_fire && u_wr) ? 32'd1 : 32'd0) << u_dst)) & WRITTEN;
            if (rd_fire) begin
                upc_q     <= upc_q + 6'd1;
                i_valid_q <= 1'b1;
            end else if (i_fire) begin
                i_valid_q <= 1'b0;
            end
            if (add_wb && add_res_tag_i == R_DET) det_ok_q <= !det_zero && !det_nan;
        end
    end

    always @(posedge clk) begin
        if (rd_fire) begin
            i_op_q  <= u_op;
            i_dst_q <= u_dst;
            i_a_q   <= u_a;
            i_b_q   <= u_b;
            i_ra_q  <= u_ra;
            i_rb_q  <= u_rb;
        end
        if (div_res_valid_i) inv_q <= div_res_i;
    end

    assign word_ready_o = loading;
    assign res_hit_o    = res_hit_q;
    assign res_t_o      = rf_tn;
    assign res_u_o      = rf_un;
    assign res_v_o      = rf_vn;
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
