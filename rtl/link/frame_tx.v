`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// frame_tx: serializes device frames onto the TX byte stream, CRC appended.
//
// Two sources, arbitrated only between frames, responses first:
//  * rsp_*: a response frame body (cmd, seq, len u16 LE, payload; rsp_last_i on its final
//    byte) from cmd_exec. frame_tx sends the sync byte, passes the body through and appends
//    the frame CRC (frame_crc: CRC-32) over it, PROTO_CRC_BYTES bytes LE.
//  * hit_*: results. When hit_valid_i is high at a frame boundary and no response waits,
//    one HITS frame is sent carrying k = min(max(hits_avail_i, 1), MAX_PAYLOAD/HIT_BYTES)
//    records (LEN = 25k fixed at frame start), each the hit word (RT_HIT_W bits) serialized LSB
//    byte first (byte i = bits 8i+7..8i: id, flags, t, u, v, prim, nodes, tris). The hit word is
//    read in place from the source and acknowledged (hit_ready_o) with its last byte, so no
//    staging buffer is needed. hits_avail_i must never exceed the number of hits the source
//    will deliver without further input (a FIFO occupancy count qualifies); tie it to 0 to
//    send one hit per frame. HITS frames carry a running 8-bit frame counter as seq.
// tx_valid_o never depends on tx_ready_i; tx_data_o is stable while tx_valid_o waits.
module frame_tx #(
    parameter integer MAX_PAYLOAD = 1024   // frame payload limit (PROTO_MAX_PAYLOAD)
) (
    input  wire         clk,
    input  wire         rst,          // synchronous, active high
    // response frame bodies (from cmd_exec)
    input  wire         rsp_valid_i,
    output wire         rsp_ready_o,
    input  wire [7:0]   rsp_data_i,
    input  wire         rsp_last_i,
    // hit results (from the hit queue)
    input  wire         hit_valid_i,
    output wire         hit_ready_o,
    input  wire [`RT_HIT_W-1:0] hit_data_i,
    input  wire [15:0]  hits_avail_i, // hits the source holds now (0 = unknown: send 1)
    // TX byte stream (to the TX FIFO)
    output wire         tx_valid_o,
    input  wire         tx_ready_i,
    output reg  [7:0]   tx_data_o,
    // status
    output wire         busy_o        // a frame is being sent
);
    // verilator lint_off UNUSEDPARAM
    // (the shared protocol header defines every protocol constant; each module uses a few)
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
    // verilator lint_on UNUSEDPARAM

    localparam integer HPF = MAX_PAYLOAD / HIT_BYTES;   // records per HITS frame
    generate
        if (HPF < 1 || HPF > 255 || HIT_BYTES != 25) begin : g_bad_hpf
            rtunit_param_error_frame_tx_hits_per_frame u_err ();
        end
    endgenerate
    localparam [31:0] HPF32     = HPF;
    localparam [31:0] HB_LAST32 = HIT_BYTES - 1;
    localparam [31:0] HB32      = HIT_BYTES;
    localparam [15:0] HPF16     = HPF32[15:0];
    localparam [4:0]  HB_LAST   = HB_LAST32[4:0];
    localparam [15:0] HB16      = HB32[15:0];

    localparam [2:0] T_IDLE = 3'd0,   // between frames
                     T_SYNC = 3'd1,   // sending the sync byte
                     T_RSP  = 3'd2,   // passing a response body through
                     T_HHDR = 3'd3,   // HITS header: cmd, seq, len lo, len hi
                     T_HREC = 3'd4,   // HITS records
                     T_CRC  = 3'd5;   // the CRC bytes (hidx_q counts them)
    localparam integer CW = 8 * PROTO_CRC_BYTES;
    localparam [31:0] CLAST32 = PROTO_CRC_BYTES - 1;
    localparam [1:0]  CRC_LAST = CLAST32[1:0];
    generate
        if (PROTO_CRC_BYTES < 1 || PROTO_CRC_BYTES > 4) begin : g_bad_crc
            rtunit_param_error_frame_tx_crc_bytes u_err ();   // hidx_q counts them in 2 bits
        end
    endgenerate

    reg [2:0]  state_q;
    reg        src_rsp_q;     // current frame is a response
    reg [CW-1:0] crc_q;       // running CRC register
    reg [7:0]  hseq_q;        // HITS frame counter
    reg [7:0]  nrec_q;        // HITS records left in this frame
    reg [15:0] hlen_q;        // HITS LEN
    reg [1:0]  hidx_q;        // header byte (T_HHDR), CRC byte (T_CRC)
    reg [4:0]  bidx_q;        // byte within the current hit record

    // k = min(max(hits_avail_i, 1), HPF) in 8 bits (HPF <= 255), so LEN is a narrow product
    wire [7:0]  k     = (hits_avail_i == 16'd0) ? 8'd1 :
                        (hits_avail_i > HPF16) ? HPF16[7:0] : hits_avail_i[7:0];
    wire [15:0] k_len = {8'd0, k} * HB16;

    wire [CW-1:0] crc_next;
    wire [CW-1:0] crc_out = crc_q ^ PROTO_CRC_XOROUT;   // the CRC as sent
    frame_crc u_crc (
        .crc_i  (crc_q),
        .byte_i (tx_data_o),
        .crc_o  (crc_next)
    );

    assign tx_valid_o  = (state_q == T_SYNC) || (state_q == T_HHDR) || (state_q == T_CRC) ||
                         (state_q == T_RSP && rsp_valid_i) ||
                         (state_q == T_HREC && hit_valid_i);
    assign rsp_ready_o = (state_q == T_RSP) && tx_ready_i;
    assign hit_ready_o = (state_q == T_HREC) && (bidx_q == HB_LAST) && tx_ready_i;
    assign busy_o      = (state_q != T_IDLE);
    wire   fire        = tx_valid_o && tx_ready_i;

    always @* begin
        tx_data_o = 8'h00;
        case (state_q)
            T_SYNC: tx_data_o = PROTO_SYNC;
            T_RSP:  tx_data_o = rsp_data_i;
            T_HHDR: begin
                case (hidx_q)
                    2'd0:    tx_data_o = RESP_HITS;
                    2'd1:    tx_data_o = hseq_q;
                    2'd2:    tx_data_o = hlen_q[7:0];
                    default: tx_data_o = hlen_q[15:8];
                endcase
            end
            T_HREC: tx_data_o = hit_data_i[8*bidx_q +: 8];
            T_CRC:  tx_data_o = crc_out[8*hidx_q +: 8];
            default: tx_data_o = 8'h00;
        endcase
    end

    always @(posedge clk) begin
        if (rst) begin
            state_q   <= T_IDLE;
            src_rsp_q <= 1'b0;
            crc_q     <= PROTO_CRC_INIT;
            hseq_q    <= 8'h00;
            nrec_q    <= 8'd0;
            hlen_q    <= 16'd0;
            hidx_q    <= 2'd0;
            bidx_q    <= 5'd0;
        end else begin
            case (state_q)
                T_IDLE: begin
                    hidx_q <= 2'd0;
                    bidx_q <= 5'd0;
                    if (rsp_valid_i) begin
                        src_rsp_q <= 1'b1;
                        state_q   <= T_SYNC;
                    end else if (hit_valid_i) begin
                        src_rsp_q <= 1'b0;
                        nrec_q    <= k;
                        hlen_q    <= k_len;
                        state_q   <= T_SYNC;
                    end
                end
                T_SYNC: begin
                    if (fire) begin
                        crc_q   <= PROTO_CRC_INIT;
                        state_q <= src_rsp_q ? T_RSP : T_HHDR;
                    end
                end
                T_RSP: begin
                    if (fire) begin
                        crc_q <= crc_next;
                        if (rsp_last_i) begin
                            hidx_q  <= 2'd0;
                            state_q <= T_CRC;
                        end
                    end
                end
                T_HHDR: begin
                    if (fire) begin
                        crc_q  <= crc_next;
                        hidx_q <= hidx_q + 1'b1;
                        if (hidx_q == 2'd3)
                            state_q <= T_HREC;   // hidx_q wraps to 0 for T_CRC
                    end
                end
                T_HREC: begin
                    if (fire) begin
                        crc_q <= crc_next;
                        if (bidx_q == HB_LAST) begin
                            bidx_q <= 5'd0;
                            nrec_q <= nrec_q - 1'b1;
                            if (nrec_q == 8'd1)
                                state_q <= T_CRC;
                        end else begin
                            bidx_q <= bidx_q + 1'b1;
                        end
                    end
                end
                T_CRC: begin
                    if (fire) begin
                        hidx_q <= hidx_q + 1'b1;
                        if (hidx_q == CRC_LAST) begin
                            state_q <= T_IDLE;
                            if (!src_rsp_q)
                                hseq_q <= hseq_q + 1'b1;
                        end
                    end
                end
                default: state_q <= T_IDLE;
            endcase
        end
    end
endmodule
`default_nettype wire
