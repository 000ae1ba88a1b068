`default_nettype none
// rewind_fifo: single-clock first-word-fall-through byte FIFO whose reader can go back.
//
// Like sync_fifo (registered read, AXI-Stream output), but a word leaves the FIFO only when
// the reader commits it: commit_i, given in a cycle that takes a word, marks every word taken
// so far, that one included, as done; rewind_i makes the reader's next word the oldest uncommitted one again
// (the output register is dropped and refilled from memory, one cycle later). frame_rx uses
// it to scan a damaged frame's bytes again, from the byte after its sync, without a copy.
//
// Capacity is DEPTH words, counting every uncommitted word (taken or not); in_ready_o is high
// whenever fewer are held. avail_o is high when a word not yet taken is held. rewind_i wins
// over commit_i and over a take in the same cycle (the reader must not count on that take).
// commit_i without a take in the same cycle is not allowed (frame_rx commits only with one).
module rewind_fifo #(
    parameter integer WIDTH = 8,   // data bits per word (>= 1)
    parameter integer DEPTH = 16   // capacity in words; a power of two >= 2
) (
    input  wire             clk,
    input  wire             rst,          // synchronous, active high: empties the FIFO
    // sink side
    input  wire             in_valid_i,
    output wire             in_ready_o,
    input  wire [WIDTH-1:0] in_data_i,
    // source side
    output wire             out_valid_o,
    input  wire             out_ready_i,
    output wire [WIDTH-1:0] out_data_o,
    input  wire             commit_i,     // the words taken so far are done
    input  wire             rewind_i,     // go back to the oldest uncommitted word
    // status
    output wire             avail_o       // a word not yet taken is held
);
    localparam integer AW = $clog2(DEPTH);
    localparam [AW:0]  NONE = {(AW+1){1'b0}};   // for a pointer that is never loaded

    generate
        if (DEPTH < 2 || (1 << AW) != DEPTH) begin : g_bad_depth
            rtunit_param_error_rewind_fifo_depth u_err ();
        end
        if (WIDTH < 1) begin : g_bad_width
            rtunit_param_error_rewind_fifo_width u_err ();
        end
    endgenerate

    // A word is read from memory only below wptr and written only at wptr, which never
    // reaches a held word: read-during-write behaviour is irrelevant (see sync_fifo).
    (* no_rw_check *)
    reg [WIDTH-1:0] mem [0:DEPTH-1];
    wire [AW:0]     wptr;        // next word written
    wire [AW:0]     rptr;        // next word read from memory into the output register
    wire [AW:0]     cptr;        // oldest uncommitted word
    reg             out_valid_q;
    reg [WIDTH-1:0] out_data_q;

    wire          in_fire   = in_valid_i && in_ready_o;
    wire          out_fire  = out_valid_q && out_ready_i;
    wire          ram_empty = (wptr == rptr);
    wire          rd_en     = !rewind_i && !ram_empty && (!out_valid_q || out_ready_i);
    // full: DEPTH words held (write and commit pointers a wrap apart)
    wire          full      = (wptr[AW] != cptr[AW]) && (wptr[AW-1:0] == cptr[AW-1:0]);

    assign in_ready_o  = !full;
    assign out_valid_o = out_valid_q;
    assign out_data_o  = out_data_q;
    assign avail_o     = out_valid_q || !ram_empty;

    always @(posedge clk) begin
        if (in_fire)
            mem[wptr[AW-1:0]] <= in_data_i;
    end

    always @(posedge clk) begin
        if (rd_en)
            out_data_q <= mem[rptr[AW-1:0]];
    end

    // rewind_i wins: the reader goes back to the oldest uncommitted word, nothing commits;
    // with a take, the words taken so far are exactly those read from memory
    fifo_ptr #(.AW(AW)) u_wptr (
        .clk(clk), .rst(rst), .step_i(in_fire), .load_i(1'b0), .load_ptr_i(NONE), .ptr_o(wptr)
    );
    fifo_ptr #(.AW(AW)) u_rptr (
        .clk(clk), .rst(rst), .step_i(rd_en), .load_i(rewind_i), .load_ptr_i(cptr), .ptr_o(rptr)
    );
    fifo_ptr #(.AW(AW)) u_cptr (
        .clk(clk), .rst(rst), .step_i(1'b0), .load_i(commit_i && !rewind_i), .load_ptr_i(rptr),
        .ptr_o(cptr)
    );

    always @(posedge clk) begin
        if (rst)
            out_valid_q <= 1'b0;
        else if (rewind_i)
            out_valid_q <= 1'b0;
        else if (rd_en)
            out_valid_q <= 1'b1;
        else if (out_fire)
            out_valid_q <= 1'b0;
    end
endmodule
`default_nettype wire
