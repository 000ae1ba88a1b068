`default_nettype none
// rt_queue: a FIFO of ray-context ids (rt_core_mt's work queues and free list).
//
// DEPTH entries of WIDTH bits in flip-flops (DEPTH is small: one entry per context), first
// word fall through: out_data_o is the head whenever out_valid_o is high. INIT_FULL = 1 fills
// the queue with 0, 1, .., DEPTH-1 at reset (the free list: every context free). A push and
// a pop may happen in the same cycle, also on a full queue (in_ready_o is high when the
// queue is not full or is being popped). Every id is in at most one queue in rt_core_mt, so
// its queues of N_CTX entries never refuse an id; the ready is there for the protocol.
//
// Drive: in_valid_i/in_ready_o/in_data_i and out_valid_o/out_ready_i/out_data_o are
// valid/ready streams; count_o is the number of entries.
module rt_queue #(
    parameter integer WIDTH     = 5,   // bits per entry
    parameter integer DEPTH     = 32,  // entries, a power of two >= 2
    parameter integer INIT_FULL = 0    // 1: holds 0 .. DEPTH-1 after reset
) (
    input  wire                   clk,
    input  wire                   rst,
    input  wire                   in_valid_i,
    output wire                   in_ready_o,
    input  wire [WIDTH-1:0]       in_data_i,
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
    endgenerate

    reg [WIDTH-1:0] mem_q [0:DEPTH-1];
    reg [AW-1:0]    rd_q, wr_q;
    reg [AW:0]      cnt_q;
    wire pop  = out_valid_o && out_ready_i;
    wire push = in_valid_i && in_ready_o;
    assign out_valid_o = (cnt_q != {(AW+1){1'b0}});
    assign in_ready_o  = (cnt_q != DEPTH[AW:0]) || out_ready_i;
    assign out_data_o  = mem_q[rd_q];
    assign count_o     = cnt_q;

    integer i;
    always @(posedge clk) begin
        if (rst) begin
            rd_q  <= {AW{1'b0}};
            wr_q  <= {AW{1'b0}};
            cnt_q <= (INIT_FULL == 1) ? DEPTH[AW:0] : {(AW+1){1'b0}};
            if (INIT_FULL == 1) begin
                for (i = 0; i < DEPTH; i = i + 1) mem_q[i] <= i[WIDTH-1:0];
            end
        end else begin
            if (push) begin
                mem_q[wr_q] <= in_data_i;
                wr_q        <= wr_q + {{(AW-1){1'b0}}, 1'b1};
            end
            if (pop) rd_q <= rd_q + {{(AW-1){1'b0}}, 1'b1};
            if (push && !pop) cnt_q <= cnt_q + {{AW{1'b0}}, 1'b1};
            if (pop && !push) cnt_q <= cnt_q - {{AW{1'b0}}, 1'b1};
        end
    end
endmodule
`default_nettype wire
