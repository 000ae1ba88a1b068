// Testbench for rt_ftables: one operation per script word (+in, 96-bit hex words
// {op[7:0], a[23:0], b[31:0], c[31:0]}), each after a random idle gap (+gap percent), and
// what every read returned on +out (one hex word per read, in order).
//   op 1: write table a[1:0], word b, data c          op 2: light port, light a, word b
//   op 3: material port, index a, word b, n_mat c      op 4: TMAT port, record a
//   op 5: MEMCRC read of table a[1:0], word b          op 6: kind_o (logged as it is)
`timescale 1ns/1ps
module tb_ftables;
    parameter integer TRI_CAP = 30;
    localparam integer TIW = $clog2(TRI_CAP);
    reg clk = 0, rst = 1;
    always #5 clk = ~clk;
    reg [95:0] items [0:(1<<16)-1];
    integer n, gap, seed, fout, pos, ph;
    reg [8*256-1:0] in_file, out_file;

    reg         we, mrd, lt_en, mt_en, tm_en;
    reg  [1:0]  tbl;
    reg  [31:0] addr, wdata;
    reg  [2:0]  lt_light;
    reg  [3:0]  lt_word;
    reg  [7:0]  mt_index;
    reg  [2:0]  mt_word;
    reg  [15:0] n_mat;
    reg  [TIW-1:0] tm_rec;
    wire [31:0] crc_rdata, lt_data, mt_data;
    wire [15:0] kind;
    wire [7:0]  tm_mat;
    reg  [7:0]  op_q, op_q2;   // op presented to the ports / read by the DUT last edge

    rt_ftables #(.TRI_CAP(TRI_CAP)) dut (
        .clk(clk), .rst(rst), .we_i(we), .tbl_i(tbl), .addr_i(addr), .wdata_i(wdata),
        .mrd_i(mrd), .crc_rdata_o(crc_rdata), .lt_en_i(lt_en), .lt_light_i(lt_light),
        .lt_word_i(lt_word), .lt_data_o(lt_data), .kind_o(kind), .mt_en_i(mt_en),
        .mt_index_i(mt_index), .mt_word_i(mt_word), .n_mat_i(n_mat), .mt_data_o(mt_data),
        .tm_en_i(tm_en), .tm_rec_i(tm_rec), .tm_mat_o(tm_mat)
    );

    initial begin
        if (!$value$plusargs("in=%s", in_file)) $fatal(1, "need +in");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n)) $fatal(1, "need +n");
        if (!$value$plusargs("gap=%d", gap)) gap = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        $readmemh(in_file, items, 0, n - 1);
        fout = $fopen(out_file, "w");
        void'($urandom(seed));
        {we, mrd, lt_en, mt_en, tm_en} = 0;
        tbl = 0; addr = 0; wdata = 0; lt_light = 0; lt_word = 0; mt_index = 0; mt_word = 0;
        n_mat = 0; tm_rec = 0; pos = 0; ph = 0; op_q = 0; op_q2 = 0;
        repeat (3) @(posedge clk);
        rst <= 0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            // the read of the previous cycle
            case (op_q2)
                8'd2: $fwrite(fout, "%08x\n", lt_data);
                8'd3: $fwrite(fout, "%08x\n", mt_data);
                8'd4: $fwrite(fout, "%08x\n", {24'd0, tm_mat});
                8'd5: $fwrite(fout, "%08x\n", crc_rdata);
                8'd6: $fwrite(fout, "%08x\n", {16'd0, kind});
                default: ;
            endcase
            {we, mrd, lt_en, mt_en, tm_en} <= 0;
            op_q2 <= op_q;
            op_q <= 8'd0;
            // the ports' inputs are scrambled when idle: outputs must hold
            lt_light <= $urandom; lt_word <= $urandom; mt_index <= $urandom;
            mt_word <= $urandom; tm_rec <= $urandom % TRI_CAP;
            if (pos >= n) begin
                if (op_q == 0 && op_q2 == 0) begin
                    $fclose(fout);
                    $finish;
                end
            end else if (($urandom % 100) >= gap) begin
                op_q <= items[pos][95:88];
                case (items[pos][95:88])
                    8'd1: begin we <= 1; tbl <= items[pos][65:64]; addr <= items[pos][63:32];
                                wdata <= items[pos][31:0]; end
                    8'd2: begin lt_en <= 1; lt_light <= items[pos][66:64];
                                lt_word <= items[pos][35:32]; end
                    8'd3: begin mt_en <= 1; mt_index <= items[pos][71:64];
                                mt_word <= items[pos][34:32]; n_mat <= items[pos][15:0]; end
                    8'd4: begin tm_en <= 1; tm_rec <= items[pos][64 +: TIW]; end
                    8'd5: begin mrd <= 1; tbl <= items[pos][65:64]; addr <= items[pos][63:32]; end
                    default: ;
                endcase
                pos = pos + 1;
            end
        end
    end
endmodule
