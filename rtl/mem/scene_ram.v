`default_nettype none
// scene_ram: one scene memory (node or triangle records) of 32-bit words.
//
// A write port driven by the command front end (scene upload) and a request/response read
// port for rt_core; a read request accepted (req_valid_i && req_ready_o) is answered one
// cycle later, in order. An external memory controller with a cache can replace this module
// behind the same read port. Two builds of the same ports and behaviour:
// - SPRAM = 0: a simple dual-port RAM, inferred as block RAM (iCE40 EBR, ECP5 DP16KD); a
//   read request is always accepted.
// - SPRAM = 1: two iCE40 UltraPlus SB_SPRAM256KA side by side (16384 words x 16 bits each:
//   the low and the high half of every word), WORDS <= 16384 and AW <= 14. An SPRAM has one
//   port, so the upload write and the core's read share it: a write cycle (we_i) takes the
//   port and holds req_ready_o low for that cycle; the response comes from the SPRAM output
//   register. The front end writes only while the core is idle, so in practice reads never
//   wait.
//
// Drive: hold we_i/waddr_i/wdata_i for one cycle per word (a write wins over a read in the
// same cycle); present req_addr_i with req_valid_i and count it accepted on a cycle with
// req_ready_o high; take resp_data_o on the cycle resp_valid_o is high. rd_waddr_i reads at
// waddr_i instead of req_addr_i (the front end's memory CRC).
module scene_ram #(
    parameter integer WORDS = 1024,   // capacity in 32-bit words (SPRAM = 1: 1..16384)
    parameter integer AW    = 10,     // address bits, >= clog2(WORDS) (SPRAM = 1: <= 14)
    parameter integer SPRAM = 0       // 0: inferred block RAM, 1: two iCE40 SPRAMs
) (
    input  wire          clk,
    input  wire          rst,
    input  wire          rd_waddr_i,   // read at waddr_i instead of req_addr_i (MEMCRC)
    // write port (scene upload)
    input  wire          we_i,
    input  wire [AW-1:0] waddr_i,
    input  wire [31:0]   wdata_i,
    // read port: request
    input  wire          req_valid_i,
    output wire          req_ready_o,
    input  wire [AW-1:0] req_addr_i,
    // read port: response, one cycle after the accepted request
    output wire          resp_valid_o,
    output wire [31:0]   resp_data_o
);
    reg    resp_valid_q;       // registered output
    assign resp_valid_o = resp_valid_q;

    generate
        if (WORDS < 1 || (1 << AW) < WORDS) begin : g_bad_aw
            rtunit_param_error_scene_ram_address_too_narrow u_err();
        end
        if (SPRAM != 0 && SPRAM != 1) begin : g_bad_style
            rtunit_param_error_scene_ram_spram u_err();
        end
        if (SPRAM == 1 && (WORDS > 16384 || AW > 14)) begin : g_bad_spram_size
            rtunit_param_error_scene_ram_spram_words u_err();
        end

        if (SPRAM == 1) begin : g_spram
            // one shared port: the write address when writing, else the read address
            wire [AW-1:0] addr = (we_i || rd_waddr_i) ? waddr_i : req_addr_i;
            wire [13:0]   addr14;
            if (AW == 14) begin : g_addr_full
                assign addr14 = addr;
            end else begin : g_addr_pad
                assign addr14 = {{(14 - AW){1'b0}}, addr};
            end
            assign req_ready_o = !we_i;
            // low and high 16 bits of each word
            SB_SPRAM256KA u_lo (
                .ADDRESS(addr14), .DATAIN(wdata_i[15:0]), .MASKWREN(4'b1111), .WREN(we_i),
                .CHIPSELECT(1'b1), .CLOCK(clk), .STANDBY(1'b0), .SLEEP(1'b0), .POWEROFF(1'b1),
                .DATAOUT(resp_data_o[15:0])
            );
            SB_SPRAM256KA u_hi (
                .ADDRESS(addr14), .DATAIN(wdata_i[31:16]), .MASKWREN(4'b1111), .WREN(we_i),
                .CHIPSELECT(1'b1), .CLOCK(clk), .STANDBY(1'b0), .SLEEP(1'b0), .POWEROFF(1'b1),
                .DATAOUT(resp_data_o[31:16])
            );
        end else begin : g_bram
            reg [31:0] mem [0:WORDS-1];
            reg [31:0] resp_data_q;
            always @(posedge clk) begin
                if (we_i) mem[waddr_i] <= wdata_i;
            end
            always @(posedge clk) begin
                resp_data_q <= mem[rd_waddr_i ? waddr_i : req_addr_i];
            end
            assign req_ready_o = 1'b1;
            assign resp_data_o = resp_data_q;
        end
    endgenerate

    // a request accepted now is answered in the next cycle
    always @(posedge clk) begin
        if (rst) resp_valid_q <= 1'b0;
        else     resp_valid_q <= (SPRAM == 1) ? req_valid_i && !we_i : req_valid_i;
    end
endmodule
`default_nettype wire
