`default_nettype none
// rt_fset: the frame unit's floating-point units behind one packed client port - fp_add and
// fp_mul, and with UNITS = 4 also fp_div and fp_sqrt. rt_frame has one for rt_shade
// (UNITS = 4) and one for rt_raygen (UNITS = 2); a unit testbench connects its client to one.
//
// Drive: fq_i / fr_o as rtl/fp/rt_fset_bus.vh lays them out, group g for unit g (FS_ADD,
// FS_MUL, FS_DIV, FS_SQRT); each group is the valid/ready request stream (operands, tag) and
// the valid/ready result stream (result, the tag unchanged) of its unit, results in request
// order per unit. fp_add and fp_mul are pipelined (ADD_STAGES / MUL_STAGES cycles, one
// operation per cycle), fp_div (DIV_BITS quotient bits per cycle) and fp_sqrt iterative, one
// operation at a time. See fp_add.v, fp_mul.v, fp_div.v, fp_sqrt.v.
module rt_fset #(
    parameter integer EXP_W      = 8,   // float exponent bits
    parameter integer MAN_W      = 23,  // float fraction bits
    parameter integer ADD_STAGES = 2,   // fp_add latency (>= 1)
    parameter integer MUL_STAGES = 2,   // fp_mul latency (>= 1)
    parameter integer DIV_BITS   = 1,   // fp_div quotient bits per cycle (1, 2)
    parameter integer TAG_W      = 8,   // tag bits of every unit
    parameter integer UNITS      = 4    // 2: adder, multiplier; 4: also divider, square root
) (
    input  wire                   clk,
    input  wire                   rst,            // synchronous, active high: drops all work
    input  wire [UNITS*(2*(EXP_W+MAN_W+1)+3+TAG_W)-1:0] fq_i,   // requests (rt_fset_bus.vh)
    output wire [UNITS*(EXP_W+MAN_W+1+2+TAG_W)-1:0]     fr_o    // responses
);
    localparam integer W = 1 + EXP_W + MAN_W;
    `include "rt_fset_bus.vh"

    generate
        if (UNITS != 2 && UNITS != 4) begin : g_bad_units
            rtunit_param_error_rt_fset_units u_err();
        end
    endgenerate

    // the buses field by field (rt_fset_bus.vh): unit u at position u of every field
    wire [UNITS-1:0]       v, sub, rr, rdy, rv;
    wire [UNITS*W-1:0]     a, b, y;
    wire [UNITS*TAG_W-1:0] tag, rtag;
    assign {tag, rr, sub, b, a, v} = fq_i;
    assign fr_o = {rtag, y, rv, rdy};

    fp_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(ADD_STAGES), .TAG_W(TAG_W)) u_add (
        .clk(clk), .rst(rst), .in_valid_i(v[FS_ADD]), .in_ready_o(rdy[FS_ADD]),
        .a_i(a[FS_ADD*W +: W]), .b_i(b[FS_ADD*W +: W]), .sub_i(sub[FS_ADD]),
        .tag_i(tag[FS_ADD*TAG_W +: TAG_W]), .out_valid_o(rv[FS_ADD]), .out_ready_i(rr[FS_ADD]),
        .y_o(y[FS_ADD*W +: W]), .tag_o(rtag[FS_ADD*TAG_W +: TAG_W]));
    fp_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .STAGES(MUL_STAGES), .TAG_W(TAG_W)) u_mul (
        .clk(clk), .rst(rst), .in_valid_i(v[FS_MUL]), .in_ready_o(rdy[FS_MUL]),
        .a_i(a[FS_MUL*W +: W]), .b_i(b[FS_MUL*W +: W]), .tag_i(tag[FS_MUL*TAG_W +: TAG_W]),
        .out_valid_o(rv[FS_MUL]), .out_ready_i(rr[FS_MUL]),
        .y_o(y[FS_MUL*W +: W]), .tag_o(rtag[FS_MUL*TAG_W +: TAG_W]));
    generate
        if (UNITS == 4) begin : g_div_sqrt
            fp_div #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W), .BITS(DIV_BITS)) u_div (
                .clk(clk), .rst(rst), .in_valid_i(v[FS_DIV]), .in_ready_o(rdy[FS_DIV]),
                .a_i(a[FS_DIV*W +: W]), .b_i(b[FS_DIV*W +: W]),
                .tag_i(tag[FS_DIV*TAG_W +: TAG_W]), .out_valid_o(rv[FS_DIV]),
                .out_ready_i(rr[FS_DIV]), .y_o(y[FS_DIV*W +: W]),
                .tag_o(rtag[FS_DIV*TAG_W +: TAG_W]));
            fp_sqrt #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TAG_W(TAG_W)) u_sqrt (
                .clk(clk), .rst(rst), .in_valid_i(v[FS_SQRT]), .in_ready_o(rdy[FS_SQRT]),
                .a_i(a[FS_SQRT*W +: W]), .tag_i(tag[FS_SQRT*TAG_W +: TAG_W]),
                .out_valid_o(rv[FS_SQRT]), .out_ready_i(rr[FS_SQRT]),
                .y_o(y[FS_SQRT*W +: W]), .tag_o(rtag[FS_SQRT*TAG_W +: TAG_W]));
        end
    endgenerate

    // fields a unit does not have: the multiplier's and divider's sub, the root's b and sub
    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, sub, b};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
