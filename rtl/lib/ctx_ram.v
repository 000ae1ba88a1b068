`default_nettype none
// ctx_ram: per-context fields (rt_core_mt's context state) in small memories: one
// synchronous write port, NRD asynchronous read ports.
//
// 2^AW words of WIDTH bits. Every read port has its own copy of the memory (all copies take
// every write), so each copy is a plain one-write, one-read memory that Yosys maps onto
// distributed RAM (ECP5 TRELLIS_DPR16X4, iCE40 logic) instead of flip-flops with a read
// multiplexer and a write enable per word. A write on a clock edge is seen by the reads
// after that edge; the contents are undefined until written (no reset).
//
// Drive: we_i/waddr_i/wdata_i write word waddr_i on the rising edge; read port r returns
// word raddr_i[AW*r +: AW] on rdata_o[WIDTH*r +: WIDTH] in the same cycle.
module ctx_ram #(
    parameter integer WIDTH = 32,  // bits per word
    parameter integer AW    = 5,   // address bits (2^AW words)
    parameter integer NRD   = 1    // read ports (1..8)
) (
    input  wire                 clk,
    input  wire                 we_i,
    input  wire [AW-1:0]        waddr_i,
    input  wire [WIDTH-1:0]     wdata_i,
    input  wire [NRD*AW-1:0]    raddr_i,
    output wire [NRD*WIDTH-1:0] rdata_o
);
    generate
        if (WIDTH < 1 || AW < 1 || AW > 10) begin : g_bad_shape
            rtunit_param_error_ctx_ram_shape u_err();
        end
        if (NRD < 1 || NRD > 8) begin : g_bad_nrd
            rtunit_param_error_ctx_ram_read_ports u_err();
        end
    endgenerate

    genvar gr;
    generate
        for (gr = 0; gr < NRD; gr = gr + 1) begin : g_rd
            reg [WIDTH-1:0] mem_q [0:(1 << AW)-1];
            always @(posedge clk) begin
                if (we_i) mem_q[waddr_i] <= wdata_i;
            end
            assign rdata_o[WIDTH*gr +: WIDTH] = mem_q[raddr_i[AW*gr +: AW]];
        end
    endgenerate
endmodule
`default_nettype wire
