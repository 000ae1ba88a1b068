// Testbench for the DP16KD model (tests/tb/ecp5/DP16KD.v): applies one stimulus word per
// clock cycle from +in (N words, hex) to both ports and writes DOA and DOB to +out, one line
// per cycle (hex, "doa dob", sampled just before the rising edge). Stimulus word, 76 bits:
//   [75:38] port B, [37:0] port A; each port {ce, we, rst, cs[2:0], ad[13:0], di[17:0]}.
// Port A decodes chip select 0b000, port B 0b101. With INIT=1 rows 0..15 and 1008..1023 start
// from INITVAL_00 / INITVAL_3F (a fixed pattern tests/system/test_postsynth.py knows).
`timescale 1ns/1ps
module tb_dp16kd;
    parameter integer WA = 18;
    parameter integer WB = 18;
    parameter integer WMA = 0;        // WRITEMODE_A: 0 NORMAL, 1 WRITETHROUGH, 2 READBEFOREWRITE
    parameter integer WMB = 0;
    parameter integer SYNC = 1;       // RESETMODE: 1 SYNC, 0 ASYNC
    parameter integer INIT = 0;

    localparam [8*15-1:0] MA = WMA == 1 ? "WRITETHROUGH" : WMA == 2 ? "READBEFOREWRITE" : "NORMAL";
    localparam [8*15-1:0] MB = WMB == 1 ? "WRITETHROUGH" : WMB == 2 ? "READBEFOREWRITE" : "NORMAL";
    localparam [319:0] IV0 = INIT ? {16{20'h5a5a5}} ^ {10{32'h12345678}} : 320'h0;
    localparam [319:0] IV3F = INIT ? {10{32'hdeadbeef}} : 320'h0;

    reg clk = 0;
    always #5 clk = ~clk;

    reg [75:0] stim [0:(1<<16)-1];
    integer n, fout, cyc;
    reg [8*256-1:0] in_file, out_file;
    reg [75:0] s = 76'd0;
    wire [37:0] a = s[37:0];
    wire [37:0] b = s[75:38];
    wire [17:0] doa, dob;

    DP16KD #(
        .DATA_WIDTH_A(WA), .DATA_WIDTH_B(WB), .WRITEMODE_A(MA), .WRITEMODE_B(MB),
        .RESETMODE(SYNC ? "SYNC" : "ASYNC"), .CSDECODE_A("0b000"), .CSDECODE_B("0b101"),
        .INITVAL_00(IV0), .INITVAL_3F(IV3F)
    ) dut (
        .DIA17(a[17]), .DIA16(a[16]), .DIA15(a[15]), .DIA14(a[14]), .DIA13(a[13]),
        .DIA12(a[12]), .DIA11(a[11]), .DIA10(a[10]), .DIA9(a[9]), .DIA8(a[8]), .DIA7(a[7]),
        .DIA6(a[6]), .DIA5(a[5]), .DIA4(a[4]), .DIA3(a[3]), .DIA2(a[2]), .DIA1(a[1]),
        .DIA0(a[0]),
        .ADA13(a[31]), .ADA12(a[30]), .ADA11(a[29]), .ADA10(a[28]), .ADA9(a[27]),
        .ADA8(a[26]), .ADA7(a[25]), .ADA6(a[24]), .ADA5(a[23]), .ADA4(a[22]), .ADA3(a[21]),
        .ADA2(a[20]), .ADA1(a[19]), .ADA0(a[18]),
        .CSA2(a[34]), .CSA1(a[33]), .CSA0(a[32]), .RSTA(a[35]), .WEA(a[36]), .CEA(a[37]),
        .OCEA(1'b1), .CLKA(clk),
        .DOA17(doa[17]), .DOA16(doa[16]), .DOA15(doa[15]), .DOA14(doa[14]), .DOA13(doa[13]),
        .DOA12(doa[12]), .DOA11(doa[11]), .DOA10(doa[10]), .DOA9(doa[9]), .DOA8(doa[8]),
        .DOA7(doa[7]), .DOA6(doa[6]), .DOA5(doa[5]), .DOA4(doa[4]), .DOA3(doa[3]),
        .DOA2(doa[2]), .DOA1(doa[1]), .DOA0(doa[0]),
        .DIB17(b[17]), .DIB16(b[16]), .DIB15(b[15]), .DIB14(b[14]), .DIB13(b[13]),
        .DIB12(b[12]), .DIB11(b[11]), .DIB10(b[10]), .DIB9(b[9]), .DIB8(b[8]), .DIB7(b[7]),
        .DIB6(b[6]), .DIB5(b[5]), .DIB4(b[4]), .DIB3(b[3]), .DIB2(b[2]), .DIB1(b[1]),
        .DIB0(b[0]),
        .ADB13(b[31]), .ADB12(b[30]), .ADB11(b[29]), .ADB10(b[28]), .ADB9(b[27]),
        .ADB8(b[26]), .ADB7(b[25]), .ADB6(b[24]), .ADB5(b[23]), .ADB4(b[22]), .ADB3(b[21]),
        .ADB2(b[20]), .ADB1(b[19]), .ADB0(b[18]),
        .CSB2(b[34]), .CSB1(b[33]), .CSB0(b[32]), .RSTB(b[35]), .WEB(b[36]), .CEB(b[37]),
        .OCEB(1'b1), .CLKB(clk),
        .DOB17(dob[17]), .DOB16(dob[16]), .DOB15(dob[15]), .DOB14(dob[14]), .DOB13(dob[13]),
        .DOB12(dob[12]), .DOB11(dob[11]), .DOB10(dob[10]), .DOB9(dob[9]), .DOB8(dob[8]),
        .DOB7(dob[7]), .DOB6(dob[6]), .DOB5(dob[5]), .DOB4(dob[4]), .DOB3(dob[3]),
        .DOB2(dob[2]), .DOB1(dob[1]), .DOB0(dob[0])
    );

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "need +n");
        $readmemh(in_file, stim, 0, n - 1);
        fout = $fopen(out_file, "w");
        cyc = 0;
    end

    // stimulus word k is on the ports at rising edge k + 1; the line logged at edge k + 2
    // shows what that edge did
    always @(posedge clk) begin
        $fwrite(fout, "%0x %0x\n", doa, dob);
        if (cyc < n) s <= stim[cyc];
        else s <= 76'd0;
        cyc = cyc + 1;
        if (cyc == n + 3) begin
            $fclose(fout);
            $finish;
        end
    end
endmodule
