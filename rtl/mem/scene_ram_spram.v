`default_nettype none
// scene_ram_spram: one scene memory of 32-bit words in two iCE40 UltraPlus SPRAMs.
//
// Same ports and behaviour as scene_ram, built from two SB_SPRAM256KA blocks side by side
// (16384 words x 16 bits each: the low and the high half of every word). An SPRAM has one
// port, so the scene-upload write and the core's read share it: a write cycle (we_i) takes
// the port and holds req_ready_o low for that cycle; otherwise a read request is accepted and
// answered one cycle later from the SPRAM output register (responses stay in request order).
// The front end writes only while the core is idle (scene upload), so in practice reads never
// wait.
//
// Drive: like scene_ram - hold we_i/waddr_i/wdata_i for one cycle per word; present
// req_addr_i with req_valid_i and count it accepted on a cycle with req_ready_o high; take
// resp_data_o on the cycle resp_valid_o is high.
module scene_ram_spram #(
    parameter integer WORDS = 16384,  // capacity in 32-bit words (1..16384)
    parameter integer AW    = 14      // address bits, clog2(WORDS) .. 14
) (
    input  wire          clk,
    input  wire          rst,
    input  wire          rd_waddr_i,   // read at waddr_i instead of req_addr_i (MEMCRC)
    // write port (scene upload); wins over a read in the same cycle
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
        if (WORDS < 1 || WORDS > 16384) begin : g_bad_words
            rtunit_param_error_scene_ram_spram_words u_err();
        end
        if (AW > 14 || (1 << AW) < WORDS) begin : g_bad_aw
            rtunit_param_error_scene_ram_spram_address_too_narrow u_err();
        end
    endgenerate

    // one shared port: the write address when writing, else the read address
    wire [AW-1:0] addr = (we_i || rd_waddr_i) ? waddr_i : req_addr_i;
    wire [13:0]   addr14;
    generate
        if (AW == 14) begin : g_addr_full
            assign addr14 = addr;
        end else begin : g_addr_pad
            assign addr14 = {{(14 - AW){1'b0}}, addr};
        end
    endgenerate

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

    always @(posedge clk) begin
        if (rst) resp_valid_q <= 1'b0;
        else     resp_valid_q <= req_valid_i && !we_i;
    end
endmodule
`default_nettype wire
