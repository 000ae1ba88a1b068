`default_nettype none
// sync_fifo: single-clock first-word-fall-through FIFO with valid/ready on both sides.
//
// Storage is a DEPTH-entry memory with a registered read (inferred as block RAM when
// WIDTH*DEPTH is large); the memory's read register is the output register, so out_data_o is
// a flop that changes only when a new word is loaded into an empty or draining output stage.
// The output obeys AXI-Stream rules: once out_valid_o is high it stays high and out_data_o
// stays stable until out_ready_i. A word written in cycle t is visible on the output in cycle
// t+2 (write, then memory read).
//
// Capacity is exactly DEPTH words (memory plus output register together); in_ready_o is high
// whenever count_o < DEPTH and does not depend on in_valid_i. count_o counts every word
// accepted and not yet delivered, including the one on the output, so a consumer may rely on
// count_o words arriving without further input.
//
// Drive: present in_data_i with in_valid_i and hold both until in_ready_o; take out_data_o on
// a cycle with out_valid_o && out_ready_i.
module sync_fifo #(
    parameter integer WIDTH = 8,   // data bits per word (>= 1)
    parameter integer DEPTH = 16   // capacity in words; a power of two >= 2
) (
    input  wire                   clk,
    input  wire                   rst,          // synchronous, active high: empties the FIFO
    // sink side
    input  wire                   in_valid_i,
    output wire                   in_ready_o,
    input  wire [WIDTH-1:0]       in_data_i,
    // source side
    output wire                   out_valid_o,
    input  wire                   out_ready_i,
    output wire [WIDTH-1:0]       out_data_o,
    // occupancy: words accepted and not yet delivered (0..DEPTH)
    output wire [$clog2(DEPTH):0] count_o
);
    localparam integer AW = $clog2(DEPTH);
    localparam [AW:0]  NONE = {(AW+1){1'b0}};   // for a pointer that is never loaded

    generate
        if (DEPTH < 2 || (1 << AW) != DEPTH) begin : g_bad_depth
            rtunit_param_error_sync_fifo_depth u_err ();
        end
        if (WIDTH < 1) begin : g_bad_width
            rtunit_param_error_sync_fifo_width u_err ();
        end
    endgenerate

    // The memory is never read at the address being written (a read needs a word in memory,
    // a write needs count < DEPTH), so read-during-write behaviour is irrelevant: no_rw_check
    // keeps Yosys from adding bypass registers and muxes around a block RAM.
    (* no_rw_check *)
    reg  [WIDTH-1:0] mem [0:DEPTH-1];
    wire [AW:0]      wptr;          // memory write pointer, one wrap bit
    wire [AW:0]      rptr;          // memory read pointer, one wrap bit
    reg  [AW:0]      count_q;       // words in memory + output register
    reg              out_valid_q;
    reg  [WIDTH-1:0] out_data_q;    // memory read register = output register

    wire in_fire   = in_valid_i && in_ready_o;
    wire out_fire  = out_valid_q && out_ready_i;
    wire ram_empty = (wptr == rptr);
    // load the output register when it is empty or being emptied and the memory has a word
    wire rd_en     = !ram_empty && (!out_valid_q || out_ready_i);

    assign in_ready_o  = (count_q != DEPTH[AW:0]);
    assign out_valid_o = out_valid_q;
    assign out_data_o  = out_data_q;
    assign count_o     = count_q;

    fifo_ptr #(.AW(AW)) u_wptr (
        .clk(clk), .rst(rst), .step_i(in_fire), .load_i(1'b0), .load_ptr_i(NONE), .ptr_o(wptr)
    );
    fifo_ptr #(.AW(AW)) u_rptr (
        .clk(clk), .rst(rst), .step_i(rd_en), .load_i(1'b0), .load_ptr_i(NONE), .ptr_o(rptr)
    );

    always @(posedge clk) begin
        if (in_fire)
            mem[wptr[AW-1:0]] <= in_data_i;
    end

    always @(posedge clk) begin
        if (rd_en)
            out_data_q <= mem[rptr[AW-1:0]];
    end

    always @(posedge clk) begin
        if (rst) begin
            count_q     <= {(AW + 1){1'b0}};
            out_valid_q <= 1'b0;
        end else begin
            if (rd_en)
                out_valid_q <= 1'b1;
            else if (out_fire)
                out_valid_q <= 1'b0;
            if (in_fire && !out_fire)
                count_q <= count_q + 1'b1;
            else if (!in_fire && out_fire)
                count_q <= count_q - 1'b1;
        end
    end

`ifdef FORMAL
    // ---------------------------------------------------------------------------------------
    // Properties (SymbiYosys, formal/sync_fifo.sby). Reset is assumed in the first cycle.
    // Shadow counters of accepted (f_in) and delivered (f_out) words, modulo 2^(AW+2), and one
    // tracked word: the f_n-th word accepted (f_n arbitrary) must come out with its data, in
    // its turn. Together with the structural invariants this closes by k-induction.
    // ---------------------------------------------------------------------------------------
    localparam integer FW = AW + 2;
    `include "formal_past.vh"

    reg  [FW-1:0]    f_in, f_out;
    (* anyconst *) reg [FW-1:0] f_n;
    reg  [WIDTH-1:0] f_data;
    reg              f_seen;      // the f_n-th word has been accepted at least once
    wire [FW-1:0]    f_cnt  = f_in - f_out;
    wire [FW-1:0]    f_dist = f_n - f_out;   // position of word f_n behind the head
    wire [AW:0]      f_ramcnt = wptr - rptr;

    always @(posedge clk) begin
        if (rst) begin
            f_in <= 0; f_out <= 0; f_seen <= 1'b0;
        end else begin
            if (in_fire) f_in <= f_in + 1'b1;
            if (out_fire) f_out <= f_out + 1'b1;
            if (in_fire && f_in == f_n) begin
                f_data <= in_data_i;
                f_seen <= 1'b1;
            end
        end
    end

    always @* begin
        if (f_past_valid && !rst) begin
            // occupancy is exact and bounded; no overflow, no underflow
            assert(f_cnt == {{(FW - AW - 1){1'b0}}, count_q});
            assert(count_q <= DEPTH);
            assert(f_ramcnt <= DEPTH);
            assert({1'b0, count_q} == {1'b0, f_ramcnt} + {{AW{1'b0}}, out_valid_q});
            assert(wptr == f_in[AW:0]);
            assert(rptr == f_out[AW:0] + {{AW{1'b0}}, out_valid_q});
            assert(in_ready_o == (count_q < DEPTH));
            if (out_valid_q) assert(count_q != 0);
            // the tracked word: not seen yet -> nothing has wrapped past it
            if (!f_seen) assert(f_in <= f_n);
            // the tracked word, while inside the FIFO, holds its data
            if (f_seen && f_dist < f_cnt) begin
                if (out_valid_q && f_dist == 0)
                    assert(out_data_q == f_data);
                else
                    assert(mem[f_n[AW-1:0]] == f_data);
            end
        end
    end

    always @(posedge clk) begin
        if (f_past_valid && !rst) begin
            // data integrity and order: word f_n leaves with the data it entered with
            if (out_fire && f_seen && f_out == f_n)
                assert(out_data_q == f_data);
        end
        if (f_past_valid && !$past(rst) && !rst) begin
            // AXI-Stream source rules
            if ($past(out_valid_q && !out_ready_i)) begin
                assert(out_valid_q);
                assert(out_data_q == $past(out_data_q));
            end
            // a word in memory reaches the output within one cycle
            if ($past(!ram_empty && !out_valid_q)) assert(out_valid_q);
        end
    end
`endif
endmodule
`default_nettype wire
