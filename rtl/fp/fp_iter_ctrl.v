`default_nettype none
// fp_iter_ctrl: the control of an iterative floating-point unit that holds one operation at a
// time (fp_div, fp_sqrt): idle -> STEPS iteration cycles -> one rounding cycle -> result
// held until taken; an operation whose result is known at acceptance (spec_i) goes straight
// to the held result.
//
// Drive: in_valid_i / in_ready_o and out_valid_o / out_ready_i are the unit's own stream
// handshakes (in_ready_o is high while idle and in the cycle the result is taken, so it
// depends combinationally on out_ready_i: back to back, one operation per latency). The
// unit's datapath loads its operands on start_o, steps on iter_o and registers the rounded
// result on round_o (and the special result on start_o with spec_i). Latency: STEPS + 2
// cycles, 1 with spec_i.
module fp_iter_ctrl #(
    parameter integer STEPS = 1     // iteration cycles (>= 1)
) (
    input  wire clk,
    input  wire rst,                // synchronous, active high: drops the operation
    input  wire in_valid_i,
    input  wire spec_i,             // the offered operation's result is known now
    output wire in_ready_o,
    output wire out_valid_o,
    input  wire out_ready_i,
    output wire start_o,            // an operation is accepted
    output wire iter_o,             // an iteration cycle
    output wire round_o             // the rounding cycle
);
    localparam integer CW   = $clog2(STEPS + 1);          // iteration counter width
    localparam integer LAST = STEPS - 1;                  // counter value of the final cycle
    localparam [1:0] S_IDLE  = 2'd0;                      // waiting for an operation
    localparam [1:0] S_ITER  = 2'd1;                      // iterating
    localparam [1:0] S_ROUND = 2'd2;                      // rounding, result register loads
    localparam [1:0] S_DONE  = 2'd3;                      // result valid, waiting for ready

    fp_check #(.COUNTS_OK(STEPS >= 1)) u_check ();      // the float units' shared checks

    reg  [1:0]    state_q;
    reg  [CW-1:0] cnt_q;            // iteration cycles done, minus one
    wire take  = (state_q == S_DONE) && out_ready_i;
    wire ready = (state_q == S_IDLE) || take;
    wire start = in_valid_i && ready;

    assign in_ready_o  = ready;
    assign out_valid_o = (state_q == S_DONE);
    assign start_o     = start;
    assign iter_o      = (state_q == S_ITER);
    assign round_o     = (state_q == S_ROUND);

    always @(posedge clk) begin
        if (rst) begin
            state_q <= S_IDLE;
        end else begin
            case (state_q)
                S_IDLE:  if (start) state_q <= spec_i ? S_DONE : S_ITER;
                S_ITER:  if (cnt_q == LAST[CW-1:0]) state_q <= S_ROUND;
                S_ROUND: state_q <= S_DONE;
                S_DONE:  if (take) state_q <= start ? (spec_i ? S_DONE : S_ITER) : S_IDLE;
                default: state_q <= S_IDLE;
            endcase
        end
    end

    // the counter needs no reset: it is loaded with every operation
    always @(posedge clk) begin
        if (start)
            cnt_q <= {CW{1'b0}};
        else if (state_q == S_ITER)
            cnt_q <= cnt_q + {{(CW-1){1'b0}}, 1'b1};
    end
endmodule
`default_nettype wire
