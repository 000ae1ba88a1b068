`default_nettype none
// fifo_ptr: one pointer of a ring buffer of 2^AW entries, with a wrap bit.
//
// ptr_o counts entries modulo 2^(AW+1): its low AW bits address the buffer and the top bit
// tells a full buffer (write and read pointers a wrap apart) from an empty one (equal). Each
// cycle it advances by step_i entries, or takes load_ptr_i instead when load_i is high (a
// FIFO's reader going back to a saved position, or a saved position catching up). rst
// (synchronous, active high) sets it to 0. The pointers of sync_fifo, rewind_fifo and
// rt_queue; the FIFO keeps its own occupancy rules.
//
// Drive: step_i (0 .. 2^STEP_W-1 entries per cycle), load_i / load_ptr_i; ptr_o is the
// register.
module fifo_ptr #(
    parameter integer AW     = 4,   // address bits (the buffer holds 2^AW entries), >= 1
    parameter integer STEP_W = 1    // bits of step_i, 1 .. AW
) (
    input  wire              clk,
    input  wire              rst,
    input  wire [STEP_W-1:0] step_i,
    input  wire              load_i,
    input  wire [AW:0]       load_ptr_i,
    output wire [AW:0]       ptr_o
);
    generate
        if (AW < 1 || STEP_W < 1 || STEP_W > AW) begin : g_bad_w
            rtunit_param_error_fifo_ptr_widths u_err();
        end
    endgenerate

    reg  [AW:0] ptr_q;
    wire [AW:0] step = {{(AW+1-STEP_W){1'b0}}, step_i};
    always @(posedge clk) begin
        if (rst)         ptr_q <= {(AW+1){1'b0}};
        else if (load_i) ptr_q <= load_ptr_i;
        else             ptr_q <= ptr_q + step;
    end
    assign ptr_o = ptr_q;
endmodule
`default_nettype wire
