`default_nettype none
// rt_queue: a FIFO of ray-context ids (rt_core_mt's work queues and free list).
//
// DEPTH entries of WIDTH bits (DEPTH is small: one entry per context), first word fall
// through: out_data_o is the head whenever out_valid_o is high. INIT_FULL = 1 fills the
// queue with 0, 1, .., DEPTH-1 at reset (the free list: every context free; flip-flops).
// NIN input ports may push in the same cycle (port 0 first, then 1, ...), together with a
// pop. Without INIT_FULL the entries sit in NB memory banks (NB = NIN rounded up to a power
// of two; entry k in bank k mod NB), so the NIN consecutive entries of one cycle's pushes go
// to different banks and each bank has one write port: small distributed RAM, not NIN-way
// written flip-flops.
// in_ready_o is high while NIN more entries fit; every id is in at most one queue in
// rt_core_mt, so its queues of N_CTX entries never refuse one.
//
// Drive: in_valid_i[j]/in_data_i[WIDTH*j +: WIDTH] are NIN push ports (push only with
// in_ready_o high); out_valid_o/out_ready_i/out_data_o a valid/ready stream; count_o the
// number of entries. Formal proof: formal/rt_queue.sby (count, pointers, order, integrity).
module rt_queue #(
    parameter integer WIDTH     = 5,   // bits per entry
    parameter integer DEPTH     = 32,  // entries, a power of two >= 2
    parameter integer INIT_FULL = 0,   // 1: holds 0 .. DEPTH-1 after reset
    parameter integer NIN       = 1    // push ports (1..8)
) (
    input  wire                   clk,
    input  wire                   rst,
    input  wire [NIN-1:0]         in_valid_i,
    output wire                   in_ready_o,
    input  wire [NIN*WIDTH-1:0]   in_data_i,
    output wire                   out_valid_o,
    input  wire                   out_ready_i,
    output wire [WIDTH-1:0]       out_data_o,
    output wire [$clog2(DEPTH):0] count_o
);
    localparam integer AW = $clog2(DEPTH);

    generate
        if (DEPTH < 2 || (1 << AW) != DEPTH) begin : g_bad_depth
            rtunit_param_error_rt_queue_depth u_err();
        end
        if (INIT_FULL != 0 && (INIT_FULL != 1 || WIDTH < AW)) begin : g_bad_init
            rtunit_param_error_rt_queue_init_full u_err();
        end
        if (NIN < 1 || NIN > 8 || NIN > DEPTH) begin : g_bad_nin
            rtunit_param_error_rt_queue_push_ports u_err();
        end
    endgenerate

    wire [AW-1:0]   rd_p, wr_p;       // read and write positions
    reg [AW:0]      cnt_q;
    wire pop = out_valid_o && out_ready_i;
    // write position of port j: wr_p + the pushes of ports 0 .. j-1
    wire [AW:0] npush [0:NIN];
    assign npush[0] = {(AW+1){1'b0}};
    genvar gj;
    generate
        for (gj = 0; gj < NIN; gj = gj + 1) begin : g_pos
            assign npush[gj+1] = npush[gj] + {{AW{1'b0}}, in_valid_i[gj]};
        end
    endgenerate
    localparam [AW:0] ROOM = DEPTH[AW:0] - NIN[AW:0];
    assign out_valid_o = (cnt_q != {(AW+1){1'b0}});
    assign in_ready_o  = (cnt_q <= ROOM);
    assign count_o     = cnt_q;
    // the entry at index peek_idx (the formal properties' view of the storage)
    wire [AW-1:0]    peek_idx;
    wire [WIDTH-1:0] peek_data;

    // the pointers' wrap bits are not used: cnt_q tells full from empty
    wire [AW:0] rd_ptr, wr_ptr;
    localparam [AW:0] NONE = {(AW+1){1'b0}};
    fifo_ptr #(.AW(AW), .STEP_W(AW)) u_wr (
        .clk(clk), .rst(rst), .step_i(npush[NIN][AW-1:0]), .load_i(1'b0), .load_ptr_i(NONE),
        .ptr_o(wr_ptr)
    );
    fifo_ptr #(.AW(AW)) u_rd (
        .clk(clk), .rst(rst), .step_i(pop), .load_i(1'b0), .load_ptr_i(NONE), .ptr_o(rd_ptr)
    );
    assign wr_p = wr_ptr[AW-1:0];
    assign rd_p = rd_ptr[AW-1:0];

    always @(posedge clk) begin
        if (rst) begin
            cnt_q <= (INIT_FULL == 1) ? DEPTH[AW:0] : {(AW+1){1'b0}};
        end else begin
            cnt_q <= cnt_q + npush[NIN] - {{AW{1'b0}}, pop};
        end
    end

    generate
        if (INIT_FULL == 1) begin : g_ff
            reg [WIDTH-1:0] mem_q [0:DEPTH-1];
            integer k;
            always @(posedge clk) begin
                if (rst) begin
                    for (k = 0; k < DEPTH; k = k + 1) mem_q[k] <= k[WIDTH-1:0];
                end else begin
                    for (k = 0; k < NIN; k = k + 1) begin
                        if (in_valid_i[k])
                            mem_q[wr_p + npush[k][AW-1:0]] <= in_data_i[WIDTH*k +: WIDTH];
                    end
                end
            end
            assign out_data_o = mem_q[rd_p];
            assign peek_data  = mem_q[peek_idx];
        end else begin : g_banks
            localparam integer LB  = (NIN > 1) ? $clog2(NIN) : 0;  // log2 NB
            localparam integer NB  = 1 << LB;
            localparam integer BAW = (AW > LB) ? AW - LB : 1;     // bank address bits
            localparam [AW-1:0] BMASK = NB[AW-1:0] - {{(AW-1){1'b0}}, 1'b1};
            wire [NB*WIDTH-1:0] rd_all, pk_all;
            genvar gb;
            for (gb = 0; gb < NB; gb = gb + 1) begin : g_bank
                localparam [AW-1:0] GB = gb;
                reg [WIDTH-1:0] bank_q [0:(1 << BAW)-1];
                reg             we;
                reg [BAW-1:0]   wa;
                reg [WIDTH-1:0] wd;
                reg [AW-1:0]    pos;
                // verilator lint_off UNUSEDSIGNAL
                reg [AW-1:0]    sh;                // (the high bits are 0)
                // verilator lint_on UNUSEDSIGNAL
                integer k;
                always @* begin
                    we = 1'b0;
                    wa = {BAW{1'b0}};
                    wd = {WIDTH{1'b0}};
                    for (k = 0; k < NIN; k = k + 1) begin
                        pos = wr_p + npush[k][AW-1:0];
                        sh  = pos >> LB;
                        if (in_valid_i[k] && (pos & BMASK) == GB) begin
                            we = 1'b1;
                            wa = sh[BAW-1:0];
                            wd = in_data_i[WIDTH*k +: WIDTH];
                        end
                    end
                end
                always @(posedge clk) begin
                    if (!rst && we) bank_q[wa] <= wd;
                end
                // verilator lint_off UNUSEDSIGNAL
                wire [AW-1:0] rd_a = rd_p >> LB;
                wire [AW-1:0] pk_a = peek_idx >> LB;
                // verilator lint_on UNUSEDSIGNAL
                assign rd_all[WIDTH*gb +: WIDTH] = bank_q[rd_a[BAW-1:0]];
                assign pk_all[WIDTH*gb +: WIDTH] = bank_q[pk_a[BAW-1:0]];
            end
            wire [AW-1:0] rd_b = rd_p & BMASK;
            wire [AW-1:0] pk_b = peek_idx & BMASK;
            assign out_data_o = rd_all[WIDTH*rd_b +: WIDTH];
            assign peek_data  = pk_all[WIDTH*pk_b +: WIDTH];
        end
    endgenerate
`ifndef FORMAL
    assign peek_idx = {AW{1'b0}};
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, peek_data, rd_ptr[AW], wr_ptr[AW]};
    // verilator lint_on UNUSEDSIGNAL
`endif

`ifdef FORMAL
    // ---------------------------------------------------------------------------------------
    // Properties (SymbiYosys, formal/rt_queue.sby; INIT_FULL = 0). Reset in the first cycle;
    // pushes only with in_ready_o (the documented contract). Shadow counters of pushed (f_in)
    // and taken (f_out) words, modulo 2^(AW+2), and one tracked word: the f_n-th pushed (f_n
    // arbitrary), whichever port it came on, must leave with its data in its turn - so the
    // queue neither loses, duplicates nor reorders ids.
    // ---------------------------------------------------------------------------------------
    localparam integer FW = AW + 2;
    `include "formal_past.vh"
    always @* if (!in_ready_o) assume(in_valid_i == {NIN{1'b0}});

    reg  [FW-1:0]    f_in, f_out;
    (* anyconst *) reg [FW-1:0] f_n;
    reg  [WIDTH-1:0] f_data;
    reg              f_seen;
    wire [FW-1:0]    f_cnt  = f_in - f_out;
    wire [FW-1:0]    f_dist = f_n - f_out;
    assign peek_idx = f_n[AW-1:0];
    integer fj;
    always @(posedge clk) begin
        if (rst) begin
            f_in <= 0; f_out <= 0; f_seen <= 1'b0;
        end else begin
            f_in <= f_in + {{(FW-AW-1){1'b0}}, npush[NIN]};
            if (pop) f_out <= f_out + 1'b1;
            for (fj = 0; fj < NIN; fj = fj + 1) begin
                if (in_valid_i[fj] && f_in + {{(FW-AW-1){1'b0}}, npush[fj]} == f_n) begin
                    f_data <= in_data_i[WIDTH*fj +: WIDTH];
                    f_seen <= 1'b1;
                end
            end
        end
    end
    always @* begin
        if (f_past_valid && !rst && INIT_FULL == 0) begin
            assert(f_cnt == {{(FW-AW-1){1'b0}}, cnt_q});
            assert(cnt_q <= DEPTH);
            assert(wr_p == f_in[AW-1:0]);
            assert(rd_p == f_out[AW-1:0]);
            if (!f_seen) assert(f_in <= f_n);
            if (f_seen && f_dist < f_cnt) assert(peek_data == f_data);
            if (out_valid_o && f_seen && f_dist == 0 && f_cnt != 0) assert(out_data_o == f_data);
        end
    end
`endif
endmodule
`default_nettype wire
