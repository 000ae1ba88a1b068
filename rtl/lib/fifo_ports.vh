// fifo_ports.vh: the stream ports every FIFO of the design has, one definition for sync_fifo
// and rewind_fifo (each adds its own status or control ports after them). The module
// declares WIDTH as a parameter and includes this file at the start of its ANSI port list.
//
// A word moves on a rising edge with valid and ready high on its side: in on the sink side
// (in_valid_i, in_ready_o, in_data_i), out on the source side (out_valid_o, out_ready_i,
// out_data_o; AXI-Stream rules: once valid, data is held until taken). rst is synchronous,
// active high, and empties the FIFO.
    input  wire             clk,
    input  wire             rst,
    // sink side
    input  wire             in_valid_i,
    output wire             in_ready_o,
    input  wire [WIDTH-1:0] in_data_i,
    // source side
    output wire             out_valid_o,
    input  wire             out_ready_i,
    output wire [WIDTH-1:0] out_data_o
