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
    reg [AW:0]      wptr_q;      // next word written
    reg [AW:0]      rptr_q;      // next word read from memory into the output register
    reg [AW:0]      cptr_q;      // oldest uncommitted word
    reg             out_valid_q;
    reg [WIDTH-1:0] out_data_q;

    wire          in_fire   = in_valid_i && in_ready_o;
    wire          out_fire  = out_valid_q && out_ready_i;
    wire          ram_empty = (wptr_q == rptr_q);
    wire          rd_en     = !rewind_i && !ram_empty && (!out_valid_q || out_ready_i);
    // full: DEPTH words held (write and commit pointers a wrap apart)
    wire          full      = (wptr_q[AW] != cptr_q[AW]) && (wptr_q[AW-1:0] == cptr_q[AW-1:0]);

    assign in_ready_o  = !full;
    assign out_valid_o = out_valid_q;
    assign out_data_o  = out_data_q;
    assign avail_o     = out_valid_q || !ram_empty;

    always @(posedge clk) begin
        if (in_fire)
            mem[wptr_q[AW-1:0]] <= in_data_i;
    end

    always @(posedge clk) begin
        if (rd_en)
            out_data_q <= mem[rptr_q[AW-1:0]];
    end

    always @(posedge clk) begin
        if (rst) begin
            wptr_q      <= {(AW + 1){1'b0}};
            rptr_q      <= {(AW + 1){1'b0}};
            cptr_q      <= {(AW + 1){1'b0}};
            out_valid_q <= 1'b0;
        end else begin
            if (in_fire)
                wptr_q <= wptr_q + 1'b1;
            if (rewind_i) begin
                rptr_q      <= cptr_q;
                out_valid_q <= 1'b0;
            end else begin
                if (rd_en)
                    rptr_q <= rptr_q + 1'b1;
                if (rd_en)
                    out_valid_q <= 1'b1;
                else if (out_fire)
                    out_valid_q <= 1'b0;
                // with a take, the words taken so far are exactly those read from memory
                if (commit_i)
                    cptr_q <= rptr_q;
            end
        end
    end
endmodule
`default_nettype wire
