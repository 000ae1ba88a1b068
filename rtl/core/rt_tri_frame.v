`default_nettype none
// rt_tri_frame: the record-in / result-out frame of a sequenced triangle test (rt_tri,
// rt_tri_wt): a LOAD -> BUSY -> DONE state machine around the unit's own program.
//
// LOAD: word_ready_o is high and every word_valid_i cycle takes one record word; widx_o is
// the index (0..11) of the word on offer, the unit's register-file write address. The
// cycle that takes word 11 pulses start_o (the unit resets its program counter) and the
// frame is BUSY from the next cycle until the unit pulses done_i (in the cycle its result
// registers load); then res_valid_o is high until res_ready_i, and the next record may
// follow immediately.
//
// Drive: word_valid_i / res_ready_i from the caller; done_i from the unit, only while busy_o.
module rt_tri_frame (
    input  wire       clk,
    input  wire       rst,
    // record word stream (the data goes straight to the unit)
    input  wire       word_valid_i,
    output wire       word_ready_o,
    output wire [3:0] widx_o,         // index of the word on offer while loading
    // the unit's program
    output wire       start_o,        // word 11 taken: the program starts next cycle
    output wire       busy_o,         // the program is running
    input  wire       done_i,         // the program ends: the result is valid next cycle
    // result stream (the data comes straight from the unit)
    output wire       res_valid_o,
    input  wire       res_ready_i
);
    `include "rt_protocol.vh"

    localparam [1:0] S_LOAD = 2'd0, S_BUSY = 2'd1, S_DONE = 2'd2;
    // the record's float words (fw/protocol.toml [layout]: four vectors, then the primitive id,
    // which the caller keeps): the index of the last
    localparam integer REC_FLOATS = TRI_WORDS - 1;
    localparam integer LAST       = REC_FLOATS - 1;
    localparam [3:0]   LAST_WORD  = LAST[3:0];

    generate
        if (REC_FLOATS != 12) begin : g_bad_layout     // rt_tri, rt_tri_wt: four xyz vectors
            rtunit_param_error_rt_tri_frame_tri_words u_err();
        end
    endgenerate

    reg [1:0] state_q;
    reg [3:0] widx_q;

    wire load = (state_q == S_LOAD);
    assign word_ready_o = load;
    assign widx_o       = widx_q;
    assign start_o      = load && word_valid_i && (widx_q == LAST_WORD);
    assign busy_o       = (state_q == S_BUSY);
    assign res_valid_o  = (state_q == S_DONE);

    always @(posedge clk) begin
        if (rst) begin
            state_q <= S_LOAD;
            widx_q  <= 4'd0;
        end else begin
            case (state_q)
                S_LOAD: begin
                    if (word_valid_i) begin
                        widx_q <= (widx_q == LAST_WORD) ? 4'd0 : widx_q + 4'd1;
                        if (widx_q == LAST_WORD) state_q <= S_BUSY;
                    end
                end
                S_BUSY: begin
                    if (done_i) state_q <= S_DONE;
                end
                default: begin // S_DONE
                    if (res_ready_i) state_q <= S_LOAD;
                end
            endcase
        end
    end
endmodule
`default_nettype wire
