`default_nettype none
// reset_sync: power-on and push-button reset for a board top, released synchronously.
//
// rst_o is high from configuration until the clock has run 2^HOLD_W cycles with rst_req_i
// low, and goes high again (two cycles after the request, through a two-flop synchronizer)
// whenever rst_req_i is high: a button, or "PLL not locked". Release is always on a clock
// edge of clk, so everything behind it sees a clean synchronous, active-high reset. The
// registers power up in the reset state through their initial values (iCE40 and ECP5 both
// configure flops to a known value).
//
// Drive: clk from the board's (PLL) clock; rst_req_i asynchronous, active high.
module reset_sync #(
    parameter integer HOLD_W = 4      // reset lasts 2^HOLD_W clocks after the request ends (1..24)
) (
    input  wire clk,
    input  wire rst_req_i,            // asynchronous reset request, active high
    output wire rst_o                 // synchronous reset, active high
);
    generate
        if (HOLD_W < 1 || HOLD_W > 24) begin : g_bad_hold
            rtunit_param_error_reset_sync_hold_w u_err();
        end
    endgenerate

    reg [1:0]        req_q;        // synchronizer for rst_req_i
    reg [HOLD_W-1:0] cnt_q;        // clocks since the request ended
    reg              rst_q;

    // power-up state (configured flop values on iCE40 and ECP5)
    initial begin
        req_q = 2'b11;
        cnt_q = {HOLD_W{1'b0}};
        rst_q = 1'b1;
    end

    always @(posedge clk) begin
        req_q <= {req_q[0], rst_req_i};
    end

    always @(posedge clk) begin
        if (req_q[1]) begin
            cnt_q <= {HOLD_W{1'b0}};
            rst_q <= 1'b1;
        end else if (!(&cnt_q)) begin
            cnt_q <= cnt_q + 1'b1;
            rst_q <= 1'b1;
        end else begin
            rst_q <= 1'b0;
        end
    end

    assign rst_o = rst_q;
endmodule
`default_nettype wire
