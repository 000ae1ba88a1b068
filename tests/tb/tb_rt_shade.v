// Testbench for rt_shade with its own rt_fpu (fp_add, fp_mul, fp_div and fp_sqrt).
//
// The program ROM is the generated build/gen/rt_shade_prog.vh (rtunit.model.shade). +in holds
// one 64-bit hex command per line, {type[3:0], ctx[7:0], n[7:0], 12'd0, data[31:0]}:
//   1 write register n of context ctx (register port), 2 set source n of context ctx (the
//   testbench's source table, read through rt_shade's source port), 3 start program n on
//   context ctx (once rt_shade takes it; another context's may still run), 4 wait until the
//   program of context ctx is done (writes "d CYCLES", its start-to-done cycles), 5 read
//   register n of context ctx (writes "r FLAGS_DATA", hex
//   {flags[3:0], data[31:0]}), 6 set ulp_shift to data.
// After the last command: "end CYCLES". Commands are taken with random idle cycles (+idle
// percent); the FP units' issue ports are stalled at random (+fpstall percent, each unit on
// its own), seeded by +seed. A read's data must come exactly once, for a read command.
`timescale 1ns/1ps
module tb_rt_shade;
    parameter integer EXP_W = 8;
    parameter integer MAN_W = 23;
    parameter integer ADD_STAGES = 2;
    parameter integer MUL_STAGES = 2;
    parameter integer DIV_BITS = 1;
    parameter integer N_CTX = 4;
    parameter integer N_THR = 2;
    localparam integer W = 1 + EXP_W + MAN_W;
    localparam integer CTX_W = (N_CTX > 1) ? $clog2(N_CTX) : 1;
    `include "rt_shade_prog.vh"

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg  [63:0] cmd [0:(1<<16)-1];
    reg  [W-1:0] src_tab [0:N_CTX*64-1];
    integer n_cmd, seed, idle_pct, fp_pct, fout, pc;
    reg [8*256-1:0] in_file, out_file;
    longint cycles = 0;
    longint t_start [0:N_CTX-1];
    longint t_done [0:N_CTX-1];

    // command being executed
    reg          busy = 0;          // a command is in progress
    reg  [63:0]  cw;
    wire [3:0]   c_type = cw[63:60];
    wire [7:0]   c_ctx  = cw[59:52];
    wire [7:0]   c_n    = cw[51:44];
    wire [31:0]  c_data = cw[31:0];
    reg  [N_CTX-1:0] running = 0;   // a started program has not finished, per context
    reg          rd_wait = 0;
    reg  [7:0]   ulp_shift = 8;
    reg  [3:0]   go = 4'hF;         // per FP unit: its issue port may move this cycle

    wire start_ready, done, src_en, x_ready, x_rvalid;
    wire [CTX_W-1:0] done_ctx;
    wire [5:0] src_addr;
    wire [CTX_W-1:0] src_ctx;
    reg  [W-1:0] src_data;
    wire [W-1:0] x_rdata;
    wire [SHADE_NFLAG-1:0] x_rflags;
    wire x_valid = busy && (c_type == 4'd1 || (c_type == 4'd5 && !rd_wait));
    wire start_valid = busy && c_type == 4'd3;

    // the issue ports stall at random: unit u's request valid and ready gated by go[u]
    // (rt_fpu_port.vh: the valid bits are the request's low field, the readies the response's)
    wire [4*(2*W+3+8)-1:0] dut_fq;
    wire [4*(W+2+8)-1:0]   fpu_fr;
    wire [4*(2*W+3+8)-1:0] fpu_fq = {dut_fq[4*(2*W+3+8)-1:4], dut_fq[3:0] & go};
    wire [4*(W+2+8)-1:0]   dut_fr = {fpu_fr[4*(W+2+8)-1:4], fpu_fr[3:0] & go};

    rt_shade #(.EXP_W(EXP_W), .MAN_W(MAN_W), .N_CTX(N_CTX), .N_THR(N_THR), .ROW_W(SHADE_ROW_W),
               .NROWS(SHADE_NROWS), .NPROG(SHADE_NPROG), .NFLAG(SHADE_NFLAG),
               .PROG(SHADE_PROG), .ENTRY(SHADE_ENTRY), .WRITTEN(SHADE_WRITTEN)) dut (
        .clk(clk), .rst(rst),
        .start_valid_i(start_valid), .start_ready_o(start_ready), .start_prog_i(c_n[3:0]),
        .start_ctx_i(c_ctx[CTX_W-1:0]), .done_o(done), .done_ctx_o(done_ctx), .ulp_shift_i(ulp_shift),
        .src_en_o(src_en), .src_addr_o(src_addr), .src_ctx_o(src_ctx), .src_data_i(src_data),
        .x_valid_i(x_valid), .x_ready_o(x_ready), .x_we_i(c_type == 4'd1),
        .x_ctx_i(c_ctx[CTX_W-1:0]), .x_reg_i(c_n[5:0]), .x_wdata_i(c_data[W-1:0]),
        .x_rvalid_o(x_rvalid), .x_rdata_o(x_rdata), .x_rflags_o(x_rflags),
        .fq_o(dut_fq), .fr_i(dut_fr));
    rt_fpu #(.EXP_W(EXP_W), .MAN_W(MAN_W), .ADD_STAGES(ADD_STAGES), .MUL_STAGES(MUL_STAGES),
              .DIV_BITS(DIV_BITS), .UNITS(4), .TAG_W(8), .DTAG_W(8)) u_fpu (
        .clk(clk), .rst(rst), .fq_i(fpu_fq), .fr_o(fpu_fr));

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_cmd)) $fatal(1, "need +n");
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("fpstall=%d", fp_pct)) fp_pct = 0;
        $readmemh(in_file, cmd, 0, n_cmd - 1);
        fout = $fopen(out_file, "w");
        pc = 0;
        void'($urandom(seed));
        repeat (4) @(posedge clk);
        rst = 0;
    end

    // source port: a synchronous read of the running context's table
    always @(posedge clk) if (src_en) src_data <= src_tab[src_ctx * 64 + src_addr];

    always @(posedge clk) begin
        cycles <= cycles + 1;
        if (!rst) begin
            go <= {($urandom % 100) >= fp_pct, ($urandom % 100) >= fp_pct,
                   ($urandom % 100) >= fp_pct, ($urandom % 100) >= fp_pct};
            if (done) begin
                if (!running[done_ctx]) $fatal(1, "done without a program");
                running[done_ctx] <= 0;
                t_done[done_ctx] = cycles;
            end
            if (x_rvalid) begin
                if (!(busy && c_type == 4'd5 && rd_wait)) $fatal(1, "unexpected read data");
                $fwrite(fout, "r %09x\n", {{(4-SHADE_NFLAG){1'b0}}, x_rflags,
                                           {(32-W){1'b0}}, x_rdata});
                rd_wait <= 0;
                busy <= 0;
            end
            if (!busy) begin
                if (pc == n_cmd) begin
                    if (running == 0) begin
                        $fwrite(fout, "end %0d\n", cycles);
                        $fclose(fout);
                        $finish;
                    end
                end else if (($urandom % 100) >= idle_pct) begin
                    cw <= cmd[pc];
                    pc <= pc + 1;
                    busy <= 1;
                end
            end else begin
                case (c_type)
                    4'd1: if (x_ready) busy <= 0;
                    4'd2: begin src_tab[c_ctx * 64 + c_n] <= c_data[W-1:0]; busy <= 0; end
                    4'd3: if (start_ready) begin
                        if (running[c_ctx]) $fatal(1, "context %0d started twice", c_ctx);
                        running[c_ctx] <= 1;
                        t_start[c_ctx] = cycles;
                        busy <= 0;
                    end
                    4'd4: if (!running[c_ctx] && !(done && done_ctx == c_ctx[CTX_W-1:0])) begin
                        $fwrite(fout, "d %0d\n", t_done[c_ctx] - t_start[c_ctx]);
                        busy <= 0;
                    end
                    4'd5: if (!rd_wait && x_ready) rd_wait <= 1;
                    4'd6: begin ulp_shift <= c_data[7:0]; busy <= 0; end
                    default: $fatal(1, "bad command %x", cw);
                endcase
            end
            if (cycles > 50_000_000) $fatal(1, "timeout");
        end
    end
endmodule
