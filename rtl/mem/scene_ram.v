`default_nettype none
// scene_ram: one scene memory (node or triangle records) of 32-bit words.
//
// A simple dual-port RAM: a write port driven by the command front end (scene upload) and a
// request/response read port for rt_core. A read request is always accepted and answered one
// cycle later, in order. On FPGAs this infers block RAM (iCE40 EBR, ECP5 DP16KD); an external
// memory controller with a cache can replace this module behind the same read port.
module scene_ram #(
    parameter integer WORDS = 1024,   // capacity in 32-bit words
    parameter integer AW    = 10      // address bits, >= clog2(WORDS)
) (
    input  wire          clk,
    input  wire          rst,
    input  wire          rd_waddr_i,   // read at waddr_i instead of req_addr_i (MEMCRC)
    // write port (scene upload)
    input  wire          we_i,
    input  wire [AW-1:0] waddr_i,
    input  wire [31:0]   wdata_i,
    // read port: request
    input  wire          req_valid_i,
    output wire          req_ready_o,
    input  wire [AW-1:0] req_addr_i,
    // read port: response, one cycle after the request
    output wire          resp_valid_o,
    output wire [31:0]   resp_data_o
);

    // registered outputs
    reg        resp_valid_q;
    reg [31:0] resp_data_q;
    assign resp_valid_o = resp_valid_q;
    assign resp_data_o  = resp_data_q;

    generate
        if (WORDS < 1 || (1 << AW) < WORDS) begin : g_bad_aw
            rtunit_param_error_scene_ram_address_too_narrow u_err();
        end
    endgenerate

    reg [31:0] mem [0:WORDS-1];

    always @(posedge clk) begin
        if (we_i) mem[waddr_i] <= wdata_i;
    end

    always @(posedge clk) begin
        resp_data_q <= mem[rd_waddr_i ? waddr_i : req_addr_i];
    end

    always @(posedge clk) begin
        if (rst) resp_valid_q <= 1'b0;
        else     resp_valid_q <= req_valid_i;
    end

    assign req_ready_o = 1'b1;
endmodule
`default_nettype wire
