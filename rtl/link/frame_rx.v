`default_nettype none
`define RT_PROTOCOL_WIDTHS_ONLY
`include "rt_protocol.vh"
// frame_rx: host frame parser with a payload buffer.
//
// Consumes the received byte stream, finds a sync byte (PROTO_SYNC), reads cmd, seq and LEN
// (u16 LE), stores the LEN payload bytes at buffer addresses 0..LEN-1, reads the PROTO_CRC_BYTES
// CRC bytes (LE) and checks them against the frame CRC (frame_crc: CRC-32) over cmd..payload:
// the CRC register runs on over the received CRC bytes and must end at the polynomial's residue
// (a constant: the CRC of a message followed by its own CRC), so no CRC byte is stored. Then it presents the frame
// (frame_valid_o with cmd/seq/len/crc_ok) and holds it, consuming no input, until the consumer
// acknowledges with frame_ready_i (valid/ready semantics: the handshake cycle means "done with
// the frame and its buffer"); the buffer is never written while a frame is presented. The
// consumer reads payload bytes through buf_rd_addr_i / buf_rd_data_o (data one cycle after the
// address; the read port is free-running).
//
// Resynchronisation (exactly like the host's FrameDecoder): the input is a rewind_fifo.
// commit_o retires the bytes taken while hunting (up to and including a sync byte) and the
// bytes of a frame whose CRC matched; rewind_o sends the reader back to the byte after the
// current candidate's sync byte, so a damaged candidate's bytes are scanned again and a frame
// that starts inside it (a lost byte makes a frame swallow the next one's head) is found:
//  * a LEN above MAX_PAYLOAD is not stored: the candidate is presented at once with
//    frame_too_long_o = 1 (crc_ok = 0, len = the received LEN) and rewound;
//  * a CRC mismatch: presented with frame_crc_ok_o = 0 and rewound;
//  * inter-byte timeout (TIMEOUT_CLKS > 0): a candidate that gets no byte for TIMEOUT_CLKS
//    cycles (its missing bytes are not coming) is rewound without being presented.
// busy_o is high while a frame is presented and, with a timeout, while a candidate is
// incomplete (the timer runs; a simulator must keep clocking).
module frame_rx #(
    parameter integer MAX_PAYLOAD  = 1024, // payload buffer bytes (2..PROTO_MAX_PAYLOAD)
    parameter integer TIMEOUT_CLKS = 0,    // inter-byte timeout in cycles (0: none, else >= 2)
    // the CRC's reflected polynomial: the protocol's; formal/frame_rx.sby proves the framing
    // with a cheaper one (any polynomial with its x^0 term works the same way)
    parameter [`RT_CRC_W-1:0] CRC_POLY = `RT_CRC_POLY
) (
    input  wire                           clk,
    input  wire                           rst,            // synchronous, active high
    // received bytes (from the RX FIFO)
    input  wire                           in_valid_i,
    output wire                           in_ready_o,
    input  wire [7:0]                     in_data_i,
    output wire                           commit_o,       // retire the bytes taken so far
    output wire                           rewind_o,       // back to the byte after the sync
    // presented frame; held stable from frame_valid_o until frame_ready_i
    output wire                           frame_valid_o,
    input  wire                           frame_ready_i,
    output wire [7:0]                     frame_cmd_o,
    output wire [7:0]                     frame_seq_o,
    output wire [15:0]                    frame_len_o,
    output wire                           frame_crc_ok_o,  // CRC matched (never with too_long)
    output wire                           frame_too_long_o,// LEN > MAX_PAYLOAD, nothing stored
    // payload buffer read port (registered: data for the address of the previous cycle)
    input  wire [$clog2(MAX_PAYLOAD)-1:0] buf_rd_addr_i,
    output wire [7:0]                     buf_rd_data_o,
    // status: a frame is presented, or a candidate waits for bytes under the timeout
    output wire                           busy_o
);

    // verilator lint_off UNUSEDPARAM
    // (the shared protocol header defines every protocol constant; each module uses a few)
`undef RT_PROTOCOL_VH
`include "rt_protocol.vh"
    // verilator lint_on UNUSEDPARAM

    // registered outputs
    reg [7:0]  frame_cmd_q;
    reg [7:0]  frame_seq_q;
    reg [15:0] frame_len_q;
    reg        frame_crc_ok_q;
    reg        frame_too_long_q;
    reg [7:0]  buf_rd_data_q;
    assign frame_cmd_o      = frame_cmd_q;
    assign frame_seq_o      = frame_seq_q;
    assign frame_len_o      = frame_len_q;
    assign frame_crc_ok_o   = frame_crc_ok_q;
    assign frame_too_long_o = frame_too_long_q;
    assign buf_rd_data_o    = buf_rd_data_q;

    localparam integer AW = $clog2(MAX_PAYLOAD);
    generate
        if (MAX_PAYLOAD < 2 || MAX_PAYLOAD > PROTO_MAX_PAYLOAD) begin : g_bad_max
            rtunit_param_error_frame_rx_max_payload u_err ();
        end
        if (TIMEOUT_CLKS < 0 || TIMEOUT_CLKS == 1) begin : g_bad_timeout
            rtunit_param_error_frame_rx_timeout u_err ();
        end
    endgenerate
    localparam [31:0] MAXP32 = MAX_PAYLOAD;
    localparam [15:0] MAXP   = MAXP32[15:0];

    localparam [3:0] S_HUNT    = 4'd0,  // looking for the sync byte
                     S_CMD     = 4'd1,
                     S_SEQ     = 4'd2,
                     S_LEN0    = 4'd3,
                     S_LEN1    = 4'd4,
                     S_PAY     = 4'd5,  // storing payload bytes
                     S_CRC     = 4'd6,  // reading the CRC bytes (crc_idx_q of them so far)
                     S_PRESENT = 4'd7;  // frame presented, waiting for frame_ready_i
    localparam integer CW = 8 * PROTO_CRC_BYTES;          // CRC bits
    localparam integer CIW = $clog2(PROTO_CRC_BYTES);     // CRC byte counter bits
    localparam [31:0] CLAST32 = PROTO_CRC_BYTES - 1;
    localparam [CIW-1:0] CRC_LAST = CLAST32[CIW-1:0];
    // the register after a message and its CRC (LE): whatever the message, M^CW applied to the
    // final xor, M the one-bit shift of the reflected CRC (0xDEBB20E3 for CRC-32/ISO-HDLC)
    function [CW-1:0] crc_residue;
        input [CW-1:0] poly;
        input [CW-1:0] xorout;
        integer k;
        begin
            crc_residue = {CW{1'b0}};
            for (k = 0; k < CW; k = k + 1)
                crc_residue = (crc_residue[0] ^ xorout[k]) ? ((crc_residue >> 1) ^ poly)
                                                           : (crc_residue >> 1);
        end
    endfunction
    localparam [CW-1:0] CRC_RESIDUE = crc_residue(CRC_POLY, PROTO_CRC_XOROUT);
    generate
        if (PROTO_CRC_BYTES < 2) begin : g_bad_crc
            rtunit_param_error_frame_rx_crc_bytes u_err ();
        end
    endgenerate

    reg [3:0]  state_q;
    reg [CW-1:0] crc_q;       // running CRC register over cmd..payload
    reg [CIW-1:0] crc_idx_q;  // CRC bytes taken so far (in S_CRC)
    reg [AW-1:0] idx_q;       // payload bytes stored so far (< LEN <= MAX_PAYLOAD)
    wire [15:0] idx_w = {{(16 - AW){1'b0}}, idx_q};

    reg [7:0]  fbuf [0:MAX_PAYLOAD-1];

    wire [7:0] src_data  = in_data_i;
    wire       take      = in_valid_i && (state_q != S_PRESENT);
    wire [CW-1:0] crc_next;
    wire [15:0] len_full = {src_data, frame_len_o[7:0]};   // LEN, valid in S_LEN1
    wire       buf_we    = take && (state_q == S_PAY);
    wire       too_long  = take && (state_q == S_LEN1) && (len_full > MAXP);
    wire       crc_last  = (state_q == S_CRC) && (crc_idx_q == CRC_LAST);
    wire       crc_match = (crc_next == CRC_RESIDUE);   // with the last CRC byte
    wire       in_frame  = (state_q != S_HUNT) && (state_q != S_PRESENT);
    wire       timed_out;

    assign in_ready_o    = (state_q != S_PRESENT);
    assign frame_valid_o = (state_q == S_PRESENT);
    assign commit_o      = take && ((state_q == S_HUNT) || (crc_last && crc_match));
    assign rewind_o      = too_long || (take && crc_last && !crc_match) || timed_out;
    assign busy_o        = (state_q == S_PRESENT) || (in_frame && TIMEOUT_CLKS != 0);

    // inter-byte timeout: cycles an incomplete candidate has waited for its next byte
    generate
        if (TIMEOUT_CLKS != 0) begin : g_timeout
            localparam integer TW = $clog2(TIMEOUT_CLKS);
            localparam [31:0] TLAST32 = TIMEOUT_CLKS - 1;
            reg [TW-1:0] wait_q;
            always @(posedge clk) begin
                if (rst || !in_frame || take || timed_out)
                    wait_q <= {TW{1'b0}};
                else
                    wait_q <= wait_q + 1'b1;
            end
            assign timed_out = in_frame && !take && (wait_q == TLAST32[TW-1:0]);
        end else begin : g_no_timeout
            assign timed_out = 1'b0;
        end
    endgenerate

    frame_crc #(.POLY(CRC_POLY)) u_crc (
        .crc_i  (crc_q),
        .byte_i (src_data),
        .crc_o  (crc_next)
    );

    // payload buffer (block RAM)
    always @(posedge clk) begin
        if (buf_we)
            fbuf[idx_q] <= src_data;
    end
    always @(posedge clk) begin
        buf_rd_data_q <= fbuf[buf_rd_addr_i];
    end

    always @(posedge clk) begin
        if (rst) begin
            state_q            <= S_HUNT;
            crc_q              <= PROTO_CRC_INIT;
            crc_idx_q          <= {CIW{1'b0}};
            idx_q              <= {AW{1'b0}};
            frame_cmd_q      <= 8'h00;
            frame_seq_q      <= 8'h00;
            frame_len_q      <= 16'd0;
            frame_crc_ok_q   <= 1'b0;
            frame_too_long_q <= 1'b0;
        end else if (timed_out) begin
            state_q <= S_HUNT;
        end else begin
            case (state_q)
                S_HUNT: begin
                    if (take && src_data == PROTO_SYNC) begin
                        state_q <= S_CMD;
                        crc_q   <= PROTO_CRC_INIT;
                    end
                end
                S_CMD: begin
                    if (take) begin
                        frame_cmd_q <= src_data;
                        crc_q         <= crc_next;
                        state_q       <= S_SEQ;
                    end
                end
                S_SEQ: begin
                    if (take) begin
                        frame_seq_q <= src_data;
                        crc_q         <= crc_next;
                        state_q       <= S_LEN0;
                    end
                end
                S_LEN0: begin
                    if (take) begin
                        frame_len_q[7:0] <= src_data;
                        crc_q              <= crc_next;
                        state_q            <= S_LEN1;
                    end
                end
                S_LEN1: begin
                    if (take) begin
                        frame_len_q[15:8] <= src_data;
                        crc_q               <= crc_next;
                        idx_q               <= {AW{1'b0}};
                        crc_idx_q           <= {CIW{1'b0}};
                        if (len_full > MAXP) begin
                            frame_too_long_q <= 1'b1;
                            frame_crc_ok_q   <= 1'b0;
                            state_q            <= S_PRESENT;
                        end else if (len_full == 16'd0) begin
                            state_q <= S_CRC;
                        end else begin
                            state_q <= S_PAY;
                        end
                    end
                end
                S_PAY: begin
                    if (take) begin
                        crc_q <= crc_next;
                        idx_q <= idx_q + 1'b1;
                        if (idx_w == frame_len_o - 1'b1)
                            state_q <= S_CRC;
                    end
                end
                S_CRC: begin
                    if (take) begin
                        crc_q     <= crc_next;
                        crc_idx_q <= crc_idx_q + 1'b1;
                        if (crc_last) begin
                            frame_crc_ok_q   <= crc_match;
                            frame_too_long_q <= 1'b0;
                            state_q          <= S_PRESENT;
                        end
                    end
                end
                S_PRESENT: begin
                    if (frame_ready_i)
                        state_q <= S_HUNT;
                end
                default: state_q <= S_HUNT;
            endcase
        end
    end

`ifdef FORMAL
    // ---------------------------------------------------------------------------------------
    // Properties (formal/frame_rx.sby, run with a small MAX_PAYLOAD), all by k-induction:
    //  * complete frames only: a presented frame took exactly cmd, seq, len, LEN payload bytes
    //    and PROTO_CRC_BYTES CRC bytes after its sync byte (a too-long one exactly the four
    //    header bytes);
    //  * CRC: frame_crc_ok_o is set exactly when the CRC bytes taken (LE) equal a shadow CRC
    //    (f_crc, final xor applied) over exactly the bytes taken from cmd to the payload's
    //    end; a too-long frame never has crc_ok;
    //  * the buffer holds the payload: an arbitrary tracked position f_i < LEN holds the byte
    //    taken there (f_byte) while the frame is presented; the buffer is written only below
    //    MAX_PAYLOAD, only while storing a payload with LEN <= MAX_PAYLOAD, never while a
    //    frame is presented, and not at all (f_buf stable) while presenting;
    //  * handshake: presented fields are held until frame_ready_i; no input is taken while
    //    presenting;
    //  * resynchronisation: commit_o and rewind_o never together; bytes are committed only
    //    while hunting or with the last byte of a frame whose CRC matched; every candidate
    //    that is presented damaged (bad CRC, too long) is rewound in the cycle it completes,
    //    so its bytes after the sync byte are scanned again;
    //  * timeout: an incomplete candidate never waits more than TIMEOUT_CLKS cycles for a
    //    byte (f_wait, an independent count), and one that does is rewound, not presented.
    // The per-state_q asserts are the inductive invariants.
    // ---------------------------------------------------------------------------------------
    `include "formal_past.vh"


    (* anyconst *) reg [AW-1:0] f_i;      // tracked payload position
    reg [15:0] f_nb;                       // bytes taken since the current frame's sync
    reg [CW-1:0] f_crc;                    // shadow CRC register over cmd..payload
    reg [CW-1:0] f_last;                   // the last CW/8 bytes taken, as a LE number
    reg [7:0]  f_byte;                     // payload byte taken at position f_i
    reg        f_have;                     // ... in the current frame
    wire       f_in_crc = (state_q == S_CMD) || (state_q == S_SEQ) || (state_q == S_LEN0) ||
                          (state_q == S_LEN1) || (state_q == S_PAY);
    wire [15:0] f_fi = {{(16 - AW){1'b0}}, f_i};
    // bit-serial reflected CRC step with CRC_POLY, written apart from frame_crc's loop
    function [CW-1:0] f_crc_byte;
        input [CW-1:0] c;
        input [7:0]    b;
        integer k;
        begin
            f_crc_byte = c;
            for (k = 0; k < 8; k = k + 1)
                f_crc_byte = (f_crc_byte[0] ^ b[k]) ? ((f_crc_byte >> 1) ^ CRC_POLY)
                                                    : (f_crc_byte >> 1);
        end
    endfunction
    // the register after n of the CRC bytes: f_crc run on over the last n bytes taken
    function [CW-1:0] f_crc_on;
        input [CW-1:0]  c;
        input [CW-1:0]  last;      // f_last: the last CW/8 bytes taken, most recent on top
        input [CIW:0]   n;
        integer j;
        begin
            f_crc_on = c;
            for (j = 0; j < PROTO_CRC_BYTES; j = j + 1)
                if (j < n)
                    f_crc_on = f_crc_byte(f_crc_on, last[8 * (PROTO_CRC_BYTES - n + j) +: 8]);
        end
    endfunction

    always @(posedge clk) begin
        if (rst) begin
            f_nb   <= 16'd0;
            f_crc  <= PROTO_CRC_INIT;
            f_last <= {CW{1'b0}};
            f_have <= 1'b0;
        end else if (take) begin
            f_last <= {src_data, f_last[CW-1:8]};
            if (state_q == S_HUNT) begin
                f_nb   <= 16'd0;
                f_crc  <= PROTO_CRC_INIT;
                f_have <= 1'b0;
            end else begin
                f_nb <= f_nb + 1'b1;
                if (f_in_crc)
                    f_crc <= f_crc_byte(f_crc, src_data);
                if (state_q == S_PAY && idx_w == f_fi) begin
                    f_byte <= src_data;
                    f_have <= 1'b1;
                end
            end
        end
    end

    wire [8*MAX_PAYLOAD-1:0] f_buf;
    genvar gi;
    generate
        for (gi = 0; gi < MAX_PAYLOAD; gi = gi + 1) begin : g_fbuf
            assign f_buf[8*gi +: 8] = fbuf[gi];
        end
    endgenerate

    always @* begin
        if (f_past_valid && !rst) begin
            // complete frames only
            if (frame_valid_o && !frame_too_long_o)
                assert(f_nb == 16'd4 + PROTO_CRC_BYTES + frame_len_o);
            if (frame_valid_o && frame_too_long_o)  assert(f_nb == 16'd4);
            // the CRC verdict
            if (frame_valid_o && !frame_too_long_o)
                assert(frame_crc_ok_o == ((f_crc ^ PROTO_CRC_XOROUT) == f_last));
            if (frame_valid_o && frame_too_long_o)
                assert(frame_len_o > MAXP && !frame_crc_ok_o);
            if (frame_valid_o && frame_crc_ok_o)
                assert(!frame_too_long_o && frame_len_q <= MAXP);
            // the presented buffer holds the payload
            if (frame_valid_o && !frame_too_long_o && f_fi < frame_len_o)
                assert(f_have && fbuf[f_i] == f_byte);
            // buffer writes
            if (buf_we) begin
                assert(idx_w < MAXP);
                assert(frame_len_q <= MAXP);
                assert(state_q != S_PRESENT);
            end
            // no input while presenting or rescanning
            if (frame_valid_o)
                assert(!in_ready_o);
            // inductive invariants
            assert(state_q <= S_PRESENT);
            if (f_in_crc)
                assert(crc_q == f_crc);
            case (state_q)
                S_CMD:  assert(f_nb == 16'd0 && !f_have);
                S_SEQ:  assert(f_nb == 16'd1 && !f_have);
                S_LEN0: assert(f_nb == 16'd2 && !f_have);
                S_LEN1: assert(f_nb == 16'd3 && !f_have);
                S_PAY: begin
                    assert(frame_len_q <= MAXP && frame_len_o != 16'd0 &&
                           idx_w < frame_len_o && f_nb == 16'd4 + idx_w && crc_idx_q == 0);
                    assert(f_have == (f_fi < idx_w));
                    if (f_have) assert(fbuf[f_i] == f_byte);
                end
                S_CRC: begin
                    assert(crc_q == f_crc_on(f_crc, f_last, {1'b0, crc_idx_q}));
                    assert(frame_len_q <= MAXP);
                    assert(f_nb == 16'd4 + frame_len_o + crc_idx_q);
                    assert(f_have == (f_fi < frame_len_o));
                    if (f_have) assert(fbuf[f_i] == f_byte);
                end
                S_PRESENT: begin
                    if (frame_too_long_o) begin
                        assert(!f_have);
                    end else begin
                        assert(frame_len_q <= MAXP);
                        assert(f_have == (f_fi < frame_len_o));
                    end
                end
                default: ;
            endcase
        end
    end

    // consecutive cycles an incomplete candidate has had no byte
    reg [15:0] f_wait;
    always @(posedge clk) begin
        if (rst || !in_frame || take || rewind_o)
            f_wait <= 16'd0;
        else
            f_wait <= f_wait + 1'b1;
    end
    always @* begin
        if (f_past_valid && !rst) begin
            assert(!(commit_o && rewind_o));
            if (commit_o)
                assert(state_q == S_HUNT || (crc_last && take && crc_match));
            if (rewind_o)
                assert(in_frame);
            if (TIMEOUT_CLKS != 0) begin
                assert(f_wait < TIMEOUT_CLKS);
                if (in_frame && !take && f_wait == TIMEOUT_CLKS - 1) assert(rewind_o);
            end else begin
                assert(!timed_out);
            end
        end
    end

    always @(posedge clk) begin
        if (f_past_valid && !rst && !$past(rst)) begin
            // a candidate presented damaged was rewound as it completed
            if (frame_valid_o && !$past(frame_valid_o) && !frame_crc_ok_o)
                assert($past(rewind_o));
            if (frame_valid_o && !$past(frame_valid_o) && frame_crc_ok_o)
                assert($past(commit_o));
            // a timeout returns to hunting without presenting anything
            if ($past(timed_out))
                assert(state_q == S_HUNT);
            if ($past(frame_valid_o && !frame_ready_i)) begin
                assert(frame_valid_o);
                assert(frame_cmd_o == $past(frame_cmd_o));
                assert(frame_seq_o == $past(frame_seq_o));
                assert(frame_len_o == $past(frame_len_o));
                assert(frame_crc_ok_o == $past(frame_crc_ok_o));
                assert(frame_too_long_o == $past(frame_too_long_o));
            end
            // the buffer does not change while a frame is presented
            if ($past(frame_valid_o) && frame_valid_o)
                assert(f_buf == $past(f_buf));
        end
    end
`endif
endmodule
`default_nettype wire
