`default_nettype none
// MULT18X18D: behavioural model of the ECP5 sysDSP 18 x 18 multiplier, for simulating
// synth_ecp5 netlists (tests/system/test_postsynth.py). Yosys's share/ecp5 declares MULT18X18D only
// as a blackbox.
//
// Modelled: the configuration Yosys's multiplier mapping (lattice/dsp_map_18x18.v) emits, an
// unregistered multiplier: P[35:0] = A[17:0] * B[17:0], each operand two's complement when
// its SIGNEDx is high and unsigned otherwise (the product's low 36 bits either way). The
// ports that mapping connects are the ones declared here (A, B, C, SIGNEDA/B, SOURCEA/B, P);
// C is the pre-adder input, unused by a plain multiply, and SOURCEx (the shift-chain input
// select) must be low - other ports or any REG_*_CLK other than "NONE" (input, pipeline or
// output registers) fail at elaboration.
module MULT18X18D (
    input  wire A17, A16, A15, A14, A13, A12, A11, A10, A9,
    input  wire A8, A7, A6, A5, A4, A3, A2, A1, A0,
    input  wire B17, B16, B15, B14, B13, B12, B11, B10, B9,
    input  wire B8, B7, B6, B5, B4, B3, B2, B1, B0,
    // verilator lint_off UNUSEDSIGNAL
    input  wire C17, C16, C15, C14, C13, C12, C11, C10, C9,
    input  wire C8, C7, C6, C5, C4, C3, C2, C1, C0,
    input  wire SOURCEA, SOURCEB,
    // verilator lint_on UNUSEDSIGNAL
    input  wire SIGNEDA, SIGNEDB,
    output wire P35, P34, P33, P32, P31, P30, P29, P28, P27, P26, P25, P24,
    output wire P23, P22, P21, P20, P19, P18, P17, P16, P15, P14, P13, P12,
    output wire P11, P10, P9, P8, P7, P6, P5, P4, P3, P2, P1, P0
);
    parameter REG_INPUTA_CLK = "NONE";
    parameter REG_INPUTB_CLK = "NONE";
    parameter REG_INPUTC_CLK = "NONE";
    parameter REG_PIPELINE_CLK = "NONE";
    parameter REG_OUTPUT_CLK = "NONE";
    parameter GSR = "ENABLED";
    parameter RESETMODE = "SYNC";

    generate
        if (REG_INPUTA_CLK != "NONE" || REG_INPUTB_CLK != "NONE" || REG_INPUTC_CLK != "NONE" ||
            REG_PIPELINE_CLK != "NONE" || REG_OUTPUT_CLK != "NONE") begin : g_bad_reg
            mult18x18d_model_error_registers_not_modelled u_err();
        end
    endgenerate

    wire [17:0] a = {A17, A16, A15, A14, A13, A12, A11, A10, A9, A8, A7, A6, A5, A4, A3, A2, A1, A0};
    wire [17:0] b = {B17, B16, B15, B14, B13, B12, B11, B10, B9, B8, B7, B6, B5, B4, B3, B2, B1, B0};
    // both operands extended to 36 bits: the low 36 bits of the product are exact
    wire [35:0] a_x = {{18{SIGNEDA & a[17]}}, a};
    wire [35:0] b_x = {{18{SIGNEDB & b[17]}}, b};
    wire [35:0] p = a_x * b_x;

    assign {P35, P34, P33, P32, P31, P30, P29, P28, P27, P26, P25, P24,
            P23, P22, P21, P20, P19, P18, P17, P16, P15, P14, P13, P12,
            P11, P10, P9, P8, P7, P6, P5, P4, P3, P2, P1, P0} = p;
endmodule
`default_nettype wire
