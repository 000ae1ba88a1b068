// scene_ram_ports.vh: the port list of a scene memory, one definition for the two
// interchangeable ones (scene_ram in block RAM, scene_ram_spram in iCE40 SPRAM; rtunit_top
// instantiates either behind the same wires). The module declares WORDS and AW as parameters
// and includes this file as its ANSI port list.
//
// Write port: one word per cycle with we_i (the scene upload; in scene_ram_spram it takes the
// single port and wins over a read in that cycle). Read port: a request (req_valid_i,
// req_addr_i) is accepted on a cycle with req_ready_o and answered one cycle later on
// resp_valid_o / resp_data_o, in order; rd_waddr_i reads at waddr_i instead (MEMCRC).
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
    // read port: response, one cycle after the accepted request
    output wire          resp_valid_o,
    output wire [31:0]   resp_data_o
