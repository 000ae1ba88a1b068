// Testbench for rt_seq: a program (PROG, NOPS rows) over a 32-register file, on one rt_fpu.
// Registers 0..NLATE-1 are "record words": each becomes known (ok_i, and its value written)
// after a random gap (+idle percent per cycle) once the program has started, and holds a
// garbage pattern before, so a row that reads one early gives a wrong result. Register 31 is
// the divider's: OP_DIV's quotient lands there (ok_i[31] once it has arrived). OP_CHK goes on
// when register 4 is not negative (sign bit clear). The unit's register file is flip-flops,
// read combinationally (READ_STAGE 0) or into operand registers at rd_en_o (READ_STAGE 1).
// One vector per line of +in: the 32 initial register values (32 bits each, LSB first, the
// float in the low W bits). Per vector one line to +out: {miss, r31, ..., r0} (32 bits per
// register). With +fstall percent the six handshakes with the rt_fpu are blocked at random.
// At the end "cycles <total>" on stdout.
`timescale 1ns/1ps
module tb_rt_seq;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer READ_STAGE = 0;
    parameter integer WB_PORTS = 2;
    parameter integer NLATE = 4;
    parameter integer NOPS = 1;
    parameter [18*NOPS-1:0] PROG = {18*NOPS{1'b1}};
    parameter [31:0] WRITTEN = 32'h7FFF_FFF0;
    localparam integer W = 1 + EXP_W + MAN_W;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;
    longint cyc = 0;
    always @(posedge clk) cyc <= cyc + 1;

    reg [1023:0] vec [0:4095];
    integer n, seed, idle_pct, fstall_pct, fout, i, k;
    reg [8*256-1:0] in_file, out_file;

    // ------------------------------------------------------------ the FP units
    `include "rt_fpu_bus.vh"
    wire [FQ_W-1:0] fq;
    wire [FR_W-1:0] fr;
    wire         add_ready, add_rvalid, mul_ready, mul_rvalid, div_ready, div_rvalid;
    wire [W-1:0] add_y, mul_y, div_y;
    wire [4:0]   add_rtag, mul_rtag;
    wire [1:0]   div_rtag;
    reg  [5:0]   stl_q = 6'd0;
    always @(posedge clk) begin
        for (int s = 0; s < 6; s++) stl_q[s] <= (($urandom % 100) < fstall_pct);
    end
    // rt_fpu's port field by field (rt_fpu_port.vh: add, mul, div at positions 0, 1, 2)
    wire [3*(2*W+3)+12-1:0] fu_req = {{1'b0, fq[FQ_DIV_TAG]}, fq[FQ_MUL_TAG +: 5],
        fq[FQ_ADD_TAG +: 5],
        fq[FQ_DIV_RR] && !stl_q[5], fq[FQ_MUL_RR] && !stl_q[3], fq[FQ_ADD_RR] && !stl_q[1],
        2'b00, fq[FQ_ADD_SUB],
        fq[FQ_DIV_B +: W], fq[FQ_MUL_B +: W], fq[FQ_ADD_B +: W],
        fq[FQ_DIV_A +: W], fq[FQ_MUL_A +: W], fq[FQ_ADD_A +: W],
        fq[FQ_DIV_V] && !stl_q[4], fq[FQ_MUL_V] && !stl_q[2], fq[FQ_ADD_V] && !stl_q[0]};
    wire [3*(W+2)+12-1:0]   fu_rsp;
    assign {div_rtag, mul_rtag, add_rtag, div_y, mul_y, add_y, div_rvalid, mul_rvalid, add_rvalid,
            div_ready, mul_ready, add_ready} = fu_rsp;
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
             .DIV_BITS(1), .UNITS(3), .TAG_W(5), .DTAG_W(2)) u_fpu (
        .clk(clk), .rst(rst), .fq_i(fu_req), .fr_o(fu_rsp));
    assign fr = fr_pack(add_ready && !stl_q[0], add_rvalid && !stl_q[1], add_y, add_rtag,
                        mul_ready && !stl_q[2], mul_rvalid && !stl_q[3], mul_y, mul_rtag,
                        div_ready && !stl_q[4], div_rvalid && !stl_q[5], div_y, div_rtag[0]);

    // ------------------------------------------------------------ the unit around rt_seq
    reg  [W-1:0] rf [0:31];
    reg  [31:0]  loaded_q;           // record words known
    reg          quot_q;             // the quotient has arrived
    reg          start;
    wire         run, done, miss, rd_en, wb_add, wb_mul;
    wire [4:0]   rd_a, rd_b, iss_a, iss_b;
    wire [5:0]   pc;
    wire [W-1:0] opa, opb;
    wire [31:0]  ok = {quot_q, 31'h7FFF_FFFF} & ~(~loaded_q & ((32'd1 << NLATE) - 32'd1));
    wire         all_loaded = &loaded_q[NLATE-1:0];
    rt_seq #(.EXP_W(EXP_W), .MAN_W(MAN_W), .NOPS(NOPS), .PROG(PROG), .WRITTEN(WRITTEN),
             .READ_STAGE(READ_STAGE), .WB_PORTS(WB_PORTS)) dut (
        .clk(clk), .rst(rst),
        .start_i(start), .fin_i(all_loaded), .ok_i(ok), .chk_i(!rf[4][W-1]),
        .run_o(run), .done_o(done), .miss_o(miss), .pc_o(pc),
        .rd_a_o(rd_a), .rd_b_o(rd_b), .rd_en_o(rd_en), .iss_a_o(iss_a), .iss_b_o(iss_b),
        .opa_i(opa), .opb_i(opb), .wb_add_o(wb_add), .wb_mul_o(wb_mul),
        .fpu_q_o(fq), .fpu_r_i(fr)
    );
    generate
        if (READ_STAGE == 1) begin : g_rd
            reg [W-1:0] qa_q, qb_q;
            always @(posedge clk) if (rd_en) begin
                qa_q <= rf[rd_a];
                qb_q <= rf[rd_b];
            end
            assign opa = qa_q;
            assign opb = qb_q;
        end else begin : g_comb
            assign opa = rf[rd_a];
            assign opb = rf[rd_b];
        end
    endgenerate
    // the two write ports may not hit one register in one cycle (WB_PORTS 1: never both)
    always @(posedge clk) begin
        if (wb_add && wb_mul && add_rtag == mul_rtag) $fatal(1, "two results for r%0d", add_rtag);
        if (wb_add) rf[add_rtag] <= add_y;
        if (wb_mul) rf[mul_rtag] <= mul_y;
        if (div_rvalid && !stl_q[5]) begin
            rf[31] <= div_y;
            quot_q <= 1'b1;
        end
        if (start) quot_q <= 1'b0;
        if (rst) quot_q <= 1'b0;
    end
    // the end of the program, seen at the edge (done_o may rise with the last record word,
    // between two falling edges)
    reg ended_q, miss_q;
    always @(posedge clk) begin
        if (start || rst) ended_q <= 1'b0;
        else if (done) begin
            ended_q <= 1'b1;
            miss_q  <= miss;
        end
    end

    function [W-1:0] reg_of;
        input [1023:0] x;
        input integer idx;
        reg_of = x[32*idx +: W];
    endfunction

    reg [1024:0] line;
    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "+in missing");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "+out missing");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "+n missing");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("fstall=%d", fstall_pct)) fstall_pct = 0;
        void'($urandom(seed));
        $readmemh(in_file, vec, 0, n - 1);
        fout = $fopen(out_file, "w");
        start = 0;
        loaded_q = 32'd0;
        repeat (3) @(posedge clk);
        rst = 0;
        for (i = 0; i < n; i = i + 1) begin
            @(negedge clk);
            // the registers the program writes and r31 start from the vector, the record
            // words from garbage until they are loaded
            for (k = 0; k < 32; k = k + 1)
                rf[k] = (k < NLATE) ? {W{1'b1}} ^ reg_of(vec[i], k) : reg_of(vec[i], k);
            loaded_q = 32'd0;
            start = 1;
            @(negedge clk);
            start = 0;
            k = 0;
            while (!ended_q) begin
                if (k < NLATE && (($urandom % 100) >= idle_pct)) begin
                    rf[k] = reg_of(vec[i], k);
                    loaded_q[k] = 1'b1;
                    k = k + 1;
                end
                @(negedge clk);
            end
            // done_o was high before the last edge: nothing is in flight, the last results
            // are written
            line[1024] = miss_q;
            for (k = 0; k < 32; k = k + 1) line[32*k +: 32] = {{(32-W){1'b0}}, rf[k]};
            $fwrite(fout, "%x\n", line);
        end
        $fclose(fout);
        $display("cycles %0d", cyc);
        $finish;
    end

    // verilator lint_off UNUSEDSIGNAL
    wire unused = &{1'b0, run, pc, iss_a, iss_b};
    // verilator lint_on UNUSEDSIGNAL
endmodule
