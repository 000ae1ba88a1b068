`default_nettype none
// rt_fpu: one set of floating-point units behind one packed port - fp_add and fp_mul, with
// UNITS = 3 also fp_div, with UNITS = 4 also fp_sqrt.
//
// rt_core has one (UNITS = 3) that its ray setup, rt_box and the intersector share: those own
// no arithmetic, they issue on the rt_fpu_bus.vh client port and the core connects the
// client that owns each unit (see rt_core, "shared units"), because the traversal never runs
// a box test and a triangle test at once. rt_frame has one for rt_shade (UNITS = 4) and one
// for rt_raygen (UNITS = 2), each connected straight to its client; a unit testbench
// connects one client directly.
//
// Drive: fq_i / fr_o as rtl/fp/rt_fpu_port.vh lays them out, field by field, unit u (FP_ADD,
// FP_MUL, FP_DIV, FP_SQRT) at position u of every field. Each unit has a valid/ready request
// stream (operands, a tag: TAG_W bits for the adder and the multiplier, DTAG_W for the
// divider and the root) and a valid/ready result stream returning the tag unchanged, results
// in request order per unit. fp_add and fp_mul are pipelined (ADD_STAGES / MUL_STAGES
// cycles, one operation per cycle); fp_div (DIV_BITS quotient bits per cycle:
// ceil((MAN_W + 2) / DIV_BITS) + 2 cycles) and fp_sqrt (MAN_W + 3) are iterative, one
// operation at a time. See fp_add.v, fp_mul.v, fp_div.v, fp_sqrt.v.
module rt_fpu #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits
    parameter integer ADD_STAGES = 2,   // fp_add latency (>= 1)
    parameter integer MUL_STAGES = 2,   // fp_mul latency (>= 1)
    parameter integer DIV_BITS   = 1,   // fp_div quotient bits per cycle (1, 2)
    parameter integer UNITS      = 3,   // 2: adder, multiplier; 3: and divider; 4: and root
    parameter integer TAG_W      = 5,   // tag bits of the adder and the multiplier
    parameter integer DTAG_W     = 2    // tag bits of the divider and the root
) (
    input  wire clk,
    input  wire rst,                    // synchronous, active high: drops all work
    // requests and responses (rt_fpu_port.vh)
    input  wire [UNITS*(2*(EXP_W+MAN_W+1)+3)+2*TAG_W+(UNITS-2)*DTAG_W-1:0] fq_i,
    output wire [UNITS*(EXP_W+MAN_W+1+2)+2*TAG_W+(UNITS-2)*DTAG_W-1:0]     fr_o
);
    localparam integer W  = 1 + EXP_W + MAN_W;
    localparam integer TW = 2 * TAG_W + (UNITS - 2) * DTAG_W;   // the tag field
    `include "rt_fpu_port.vh"

    generate
        if (UNITS < 2 || UNITS > 4) begin : g_bad_units
            rtunit_param_error_rt_fpu_units u_err();
        end
        if (TAG_W < 1 || DTAG_W < 1) begin : g_bad_tag
            rtunit_param_error_rt_fpu_tag_width u_err();
        end
    endgenerate

    // the buses field by field (rt_fpu_port.vh): unit u at position u of every field
    wire [UNITS-1:0]   v, sub, rr, rdy, rv;
    wire [UNITS*W-1:0] a, b, y;
    wire [TW-1:0]      tag, rtag;
    assign {tag, rr, sub, b, a, v} = fq_i;
    assign fr_o = {rtag, y, rv, rdy};

    fp_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES), .TAG_W(TAG_W)) u_add (
        .clk(clk), .rst(rst), .in_valid_i(v[FP_ADD]), .in_ready_o(rdy[FP_ADD]),
        .a_i(a[FP_ADD*W +: W]), .b_i(b[FP_ADD*W +: W]), .sub_i(sub[FP_ADD]),
        .tag_i(tag[0 +: TAG_W]), .out_valid_o(rv[FP_ADD]), .out_ready_i(rr[FP_ADD]),
        .y_o(y[FP_ADD*W +: W]), .tag_o(rtag[0 +: TAG_W]));
    fp_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES), .TAG_W(TAG_W)) u_mul (
        .clk(clk), .rst(rst), .in_valid_i(v[FP_MUL]), .in_ready_o(rdy[FP_MUL]),
        .a_i(a[FP_MUL*W +: W]), .b_i(b[FP_MUL*W +: W]), .tag_i(tag[TAG_W +: TAG_W]),
        .out_valid_o(rv[FP_MUL]), .out_ready_i(rr[FP_MUL]),
        .y_o(y[FP_MUL*W +: W]), .tag_o(rtag[TAG_W +: TAG_W]));
    generate
        if (UNITS >= 3) begin : g_div
            fp_div #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(DTAG_W), .BITS(DIV_BITS)) u_div (
                .clk(clk), .rst(rst), .in_valid_i(v[FP_DIV]), .in_ready_o(rdy[FP_DIV]),
                .a_i(a[FP_DIV*W +: W]), .b_i(b[FP_DIV*W +: W]),
                .tag_i(tag[2*TAG_W +: DTAG_W]), .out_valid_o(rv[FP_DIV]),
                .out_ready_i(rr[FP_DIV]), .y_o(y[FP_DIV*W +: W]),
                .tag_o(rtag[2*TAG_W +: DTAG_W]));
        end
        if (UNITS == 4) begin : g_sqrt
            fp_sqrt #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(DTAG_W)) u_sqrt (
                .clk(clk), .rst(rst), .in_valid_i(v[FP_SQRT]), .in_ready_o(rdy[FP_SQRT]),
                .a_i(a[FP_SQRT*W +: W]), .tag_i(tag[2*TAG_W+DTAG_W +: DTAG_W]),
                .out_valid_o(rv[FP_SQRT]), .out_ready_i(rr[FP_SQRT]),
                .y_o(y[FP_SQRT*W +: W]), .tag_o(rtag[2*TAG_W+DTAG_W +: DTAG_W]));
        end
    endgenerate

    // fields a unit does not have: the multiplier's, divider's and root's sub, the root's b
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, sub, b};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
