`default_nettype none
// verilator lint_off PINCONNECTEMPTY
// (unused outputs of the comparators are left open on purpose)
// rt_tri: Moller-Trumbore ray/triangle test on a stored (p0, e1, e2, n) record.
//
// rt_seq (the shared micro-sequencer) runs a fixed program (PROG below) over this unit's
// register file and issues its operations in order to the pipelined adder and multiplier
// (and the divider) of an rt_fpu on the fpu_q_o / fpu_r_i client port (rt_fpu_bus.vh; any
// latency, any stalls). An operation issues as soon as its operands are known, while
// earlier ones are still in flight: every register written by the program has a pending
// bit (set when an operation that writes it reads its operands, cleared when its result
// comes back; the result's tag is the destination register), a record register is known once its word is loaded, 1/det once the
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
    input  wire                   ray_start_i,  // a new ray (rt_tri_wt's; no per-ray setup here)
    // ray, stable during a test; word k at [k*W +: W]: o.x o.y o.z d.x d.y d.z tmin tbest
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
    // divider (one at a time)
    output wire [6*(EXP_W+MAN_W+1)+17:0] fpu_q_o,
    input  wire [3*(EXP_W+MAN_W+1)+16:0] fpu_r_i
);
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam [W-1:0] ONE = {1'b0, 1'b0, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
    `include "rt_seq_ops.vh"
    `include "rt_fpu_bus.vh"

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

    // the results (rt_seq issues the operations and keeps the pending bits)
    wire         add_rv   = fpu_r_i[FR_ADD_V];
    wire [W-1:0] add_r    = fpu_r_i[FR_ADD_Y +: W];
    wire [4:0]   add_rtag = fpu_r_i[FR_ADD_TAG +: 5];
    wire [W-1:0] mul_r    = fpu_r_i[FR_MUL_Y +: W];
    wire [4:0]   mul_rtag = fpu_r_i[FR_MUL_TAG +: 5];
    wire         div_rv   = fpu_r_i[FR_DIV_V];
    wire [W-1:0] div_r    = fpu_r_i[FR_DIV_Y +: W];
    // verilator lint_off UNUSEDSIGNAL
    wire unused_r = &{1'b0, fpu_r_i};    // the handshakes are rt_seq's
    wire unused_start = ray_start_i;     // no per-ray setup
    // verilator lint_on UNUSEDSIGNAL

    // ---------------------------------------------------------------- the program
    // Ordered so that independent work fills the units' latency (issue is in order, one
    // operation per cycle at best): det's products as soon as n is loaded, the cross product,
    // the two edge dot products, 1/det as soon as det is back, tn = c.n (only t needs it) and
    // the scaling by 1/det last. No register is written again before the program has read it
    // (the destination check only guards edits). Every add into R_DET latches det_ok; the
    // last one is det. The one add into R_VN (row 30) is negated on its way back.
    localparam integer NOPS = 37;
    localparam [SEQ_ROW_W*NOPS-1:0] PROG = {
        // c = p0 - o
        {OP_SUB,  R_CX,  R_CX,  S_OX },   // 0
        {OP_SUB,  R_CY,  R_CY,  S_OY },   // 1
        {OP_SUB,  R_CZ,  R_CZ,  S_OZ },   // 2
        // the cross product r = c x d (rx = cy*dz - cz*dy, ry = cz*dx - cx*dz,
        // rz = cx*dy - cy*dx) and det = (dx*nx + dy*ny) + dz*nz as soon as n is in
        {OP_MUL,  R_T1,  R_CY,  S_DZ },   // 3
        {OP_MUL,  R_T2,  R_CZ,  S_DY },   // 4
        {OP_MUL,  R_UN,  R_CZ,  S_DX },   // 5
        {OP_MUL,  R_S,   R_CX,  S_DZ },   // 6
        {OP_MUL,  R_DET, S_DX,  R_NX },   // 7
        {OP_MUL,  R_VN,  S_DY,  R_NY },   // 8
        {OP_MUL,  R_TN,  S_DZ,  R_NZ },   // 9
        {OP_MUL,  R_T3,  R_CX,  S_DY },   // 10
        {OP_MUL,  R_T4,  R_CY,  S_DX },   // 11
        {OP_SUB,  R_RX,  R_T1,  R_T2 },   // 12
        {OP_SUB,  R_RY,  R_UN,  R_S  },   // 13
        {OP_ADD,  R_DET, R_DET, R_VN },   // 14
        {OP_SUB,  R_RZ,  R_T3,  R_T4 },   // 15
        // un = e2.r, vn = -(e1.r) (partial sums in R_UN, R_S), 1/det, tn = c.n
        {OP_MUL,  R_UN,  R_E2X, R_RX },   // 16
        {OP_MUL,  R_S,   R_E1X, R_RX },   // 17
        {OP_ADD,  R_DET, R_DET, R_TN },   // 18
        {OP_MUL,  R_T2,  R_E2Y, R_RY },   // 19
        {OP_MUL,  R_T3,  R_E1Y, R_RY },   // 20
        {OP_MUL,  R_T4,  R_E2Z, R_RZ },   // 21
        {OP_DIV,  R_DET, S_ONE, R_DET},   // 22
        {OP_MUL,  R_VN,  R_E1Z, R_RZ },   // 23
        {OP_ADD,  R_UN,  R_UN,  R_T2 },   // 24
        {OP_ADD,  R_S,   R_S,   R_T3 },   // 25
        {OP_MUL,  R_TN,  R_CX,  R_NX },   // 26
        {OP_MUL,  R_T1,  R_CY,  R_NY },   // 27
        {OP_MUL,  R_T2,  R_CZ,  R_NZ },   // 28
        {OP_ADD,  R_UN,  R_UN,  R_T4 },   // 29
        {OP_ADD , R_VN,  R_S,   R_VN },   // 30  (negated: R_VN)
        {OP_ADD,  R_TN,  R_TN,  R_T1 },   // 31
        // u, v, t, u + v
        {OP_MUL,  R_UN,  R_UN,  S_INV},   // 32
        {OP_MUL,  R_VN,  R_VN,  S_INV},   // 33
        {OP_ADD,  R_TN,  R_TN,  R_T2 },   // 34
        {OP_ADD,  R_S,   R_UN,  R_VN },   // 35
        {OP_MUL,  R_TN,  R_TN,  S_INV}    // 36
    };

    // ---------------------------------------------------------------- state
    // rt_tri_frame loads the record and presents the result; the program runs from the
    // first record word until done
    wire        loading, busy, done;
    wire [3:0]  widx;                // record word on offer
    wire        load_we = loading && word_valid_i;          // a record word is taken
    wire        first   = load_we && (widx == 4'd0);
    reg  [W-1:0] inv_q;
    reg         inv_valid_q;         // 1/det has arrived
    reg         det_ok_q;
    reg         res_hit_q;
    wire [5:0]  pc;
    wire [4:0]  u_a, u_b, i_a, i_b;  // the row read, the row issuing
    wire        rd_fire;             // the row is read
    wire        add_wb, mul_wb;      // results written back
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
                S_OX:    rd = ray_i[0*W +: W];
                S_OY:    rd = ray_i[1*W +: W];
                S_OZ:    rd = ray_i[2*W +: W];
                S_DX:    rd = ray_i[3*W +: W];
                S_DY:    rd = ray_i[4*W +: W];
                S_DZ:    rd = ray_i[5*W +: W];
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
    wire u_ra = in_rec(u_a, pc < 6'd3);
    wire u_rb = in_rec(u_b, 1'b0);

    // known beside the pending bits: a record word once loaded, 1/det once it has arrived
    reg [31:0] ok;
    integer k;
    always @* begin
        ok = 32'hFFFF_FFFF;
        for (k = 0; k < 12; k = k + 1)
            ok[k] = !loading || (k < widx);
        ok[S_INV] = inv_valid_q;
    end

    // ---------------------------------------------------------------- write back
    // the record bank takes the record words; the other bank one result per cycle, an
    // adder result first, then a multiplier result
    wire         rf_we    = add_wb || mul_wb;
    wire [4:0]   rf_waddr = add_rv ? add_rtag : mul_rtag;
    wire [W-1:0] add_y    = (add_rtag == R_VN) ? {~add_r[W-1], add_r[W-2:0]}
                                                    : add_r;
    wire [W-1:0] rf_wdata = add_rv ? add_y : mul_r;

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

    wire [W-1:0] opa = is_src(i_a) ? rd(i_a) : rf_a;
    wire [W-1:0] opb = is_src(i_b) ? rd(i_b) : rf_b;

    // ---------------------------------------------------------------- sequencer
    // operands read one cycle before they issue; one result written back per cycle
    rt_seq #(.EXP_W(EXP_W), .MAN_W(MAN_W), .NOPS(NOPS), .PROG(PROG), .WRITTEN(WRITTEN),
             .READ_STAGE(1), .WB_PORTS(1)) u_seq (
        .clk(clk), .rst(rst),
        .start_i(first), .fin_i(busy), .ok_i(ok), .chk_i(1'b1),
        .run_o(), .done_o(done), .miss_o(), .pc_o(pc),
        .rd_a_o(u_a), .rd_b_o(u_b), .rd_en_o(rd_fire), .iss_a_o(i_a), .iss_b_o(i_b),
        .opa_i(opa), .opb_i(opb), .wb_add_o(add_wb), .wb_mul_o(mul_wb),
        .fpu_q_o(fpu_q_o), .fpu_r_i(fpu_r_i)
    );

    // det tests on the raw adder output
    wire det_zero = (add_r[W-2:MAN_W] == {EXP_W{1'b0}});
    wire det_nan  = (add_r[W-2:MAN_W] == {EXP_W{1'b1}})
                    && (add_r[MAN_W-1:0] != {MAN_W{1'b0}});

    // ---------------------------------------------------------------- final compare
    // edge tests (rt_mt_edge), then tmin <= t < tbest with 1/det not flushed (rt_t_range)
    wire edges_ok, t_ok;
    rt_mt_edge #(.EXP_W(EXP_W), .MAN_W(MAN_W), .EDGE_TOL(EDGE_TOL)) u_edge (
        .u_i(rf_un), .v_i(rf_vn), .s_i(rf_s), .inside_o(edges_ok)
    );
    rt_t_range #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_t_range (
        .t_i(rf_tn), .tmin_i(ray_i[6*W +: W]), .tbest_i(ray_i[7*W +: W]), .inv_i(inv_q), .ok_o(t_ok)
    );
    wire hit_now = det_ok_q && edges_ok && t_ok;

    // ---------------------------------------------------------------- frame
    rt_tri_frame u_frame (
        .clk(clk), .rst(rst),
        .word_valid_i(word_valid_i), .word_ready_o(loading), .widx_o(widx),
        .start_o(), .busy_o(busy), .done_i(done),
        .res_valid_o(res_valid_o), .res_ready_i(res_ready_i)
    );

    always @(posedge clk) begin
        if (rst) begin
            inv_valid_q <= 1'b0;
            det_ok_q    <= 1'b0;
            res_hit_q   <= 1'b0;
        end else begin
            if (div_rv) inv_valid_q <= 1'b1;
            if (first)  inv_valid_q <= 1'b0;
            if (done)   res_hit_q   <= hit_now;
            if (add_wb && add_rtag == R_DET) det_ok_q <= !det_zero && !det_nan;
        end
    end

    always @(posedge clk) begin
        if (rd_fire) begin
            i_ra_q <= u_ra;
            i_rb_q <= u_rb;
        end
        if (div_rv) inv_q <= div_r;
    end

    assign word_ready_o = loading;
    assign res_o        = {rf_vn, rf_un, rf_tn, res_hit_q};
endmodule
// verilator lint_on PINCONNECTEMPTY
`default_nettype wire
