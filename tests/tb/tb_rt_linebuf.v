// Testbench for rt_linebuf: +frames frames (default 1; the first with +flags, the others with
// +flags2) of +width x +height pixels each, one after another, from a hex file of
// pixel writes (+wr: one {y u16, x u16, rgb u24} word a line, in the order given, held until
// taken, with random idle cycles +idle percent), a host that acknowledges the rows it has seen
// complete but the last (soon after they arrive; all of them when nothing moves) and asks for random rows (extra requests with probability
// +rq per mille a cycle: ack = the rows seen minus a random lag 0..2, want = a random row near
// the window or 0xFFFF), and random
// backpressure on the output (+bp percent). When every row has been seen it acknowledges the
// whole frame and stops a few cycles after the answer. Logs to +out, one event a line:
//   S cycle                a frame starts (start_i sampled)
//   W cycle x y            a pixel taken
//   R cycle seq ack want   a request taken
//   B cycle                a frame body's first byte became valid
//   O byte last            a body byte taken
//   E pixels_out lines_resent frames active   at the end, once the last frame is over and
//                          the buffer has been quiet for 20 cycles ("timeout" if it stalls)
// tests/rtl/test_linebuf.py checks the log against rtunit.link.linebuf.LineBuffer.
`timescale 1ns/1ps
module tb_rt_linebuf;
    parameter integer MAX_WIDTH   = 64;
    parameter integer WINDOW      = 4;
    parameter integer MAX_PAYLOAD = 1024;

    reg clk = 0, rst = 1;
    always #5 clk = ~clk;

    reg [55:0] wrs [0:(1<<16)-1];
    integer n_wr, seed, idle_pct, bp_pct, rq_pm, fout, cyc, nw, width, height, flags, flags2;
    integer n_frames, frame_no, cur_flags;
    reg [7:0] sframe;
    integer seen, acked, stuck, lag, quiet, in_body, bidx, b_y, b_x0, b_n, b_cmd, final_sent, r;
    reg [8*256-1:0] wr_file, out_file;

    reg         start;
    reg         wr_valid;
    wire        wr_ready;
    reg  [15:0] wr_x, wr_y;
    reg  [23:0] wr_rgb;
    reg         req_valid;
    wire        req_ready;
    reg  [7:0]  req_seq;
    reg  [15:0] req_ack, req_want;
    wire        out_valid, out_last;
    reg         out_ready;
    wire [7:0]  out_data;
    wire [31:0] pixels_out, lines_resent, frames;
    wire        active;
    wire [15:0] row_limit;

    rt_linebuf #(.MAX_WIDTH(MAX_WIDTH), .WINDOW(WINDOW), .MAX_PAYLOAD(MAX_PAYLOAD)) dut (
        .clk(clk), .rst(rst),
        .start_i(start), .start_frame_i(sframe), .start_width_i(width[15:0]),
        .start_height_i(height[15:0]), .start_flags_i(cur_flags[7:0]), .abort_i(1'b0),
        .active_o(active), .row_limit_o(row_limit),
        .wr_valid_i(wr_valid), .wr_ready_o(wr_ready), .wr_x_i(wr_x), .wr_y_i(wr_y),
        .wr_rgb_i(wr_rgb),
        .req_valid_i(req_valid), .req_ready_o(req_ready), .req_seq_i(req_seq),
        .req_ack_i(req_ack), .req_want_i(req_want),
        .out_valid_o(out_valid), .out_ready_i(out_ready), .out_data_o(out_data),
        .out_last_o(out_last),
        .stats_clear_i(1'b0), .pixels_out_o(pixels_out), .lines_resent_o(lines_resent),
        .frames_o(frames)
    );

    initial begin
        if (!$value$plusargs("wr=%s", wr_file)) $fatal(1, "need +wr");
        if (!$value$plusargs("out=%s", out_file)) $fatal(1, "need +out");
        if (!$value$plusargs("n=%d", n_wr)) $fatal(1, "need +n");
        if (!$value$plusargs("width=%d", width)) $fatal(1, "need +width");
        if (!$value$plusargs("height=%d", height)) $fatal(1, "need +height");
        if (!$value$plusargs("flags=%d", flags)) flags = 0;
        if (!$value$plusargs("flags2=%d", flags2)) flags2 = flags;
        if (!$value$plusargs("frames=%d", n_frames)) n_frames = 1;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct)) idle_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (!$value$plusargs("rq=%d", rq_pm)) rq_pm = 10;
        $readmemh(wr_file, wrs, 0, n_wr - 1);
        fout = $fopen(out_file, "w");
        start = 0; wr_valid = 0; wr_x = 0; wr_y = 0; wr_rgb = 0;
        req_valid = 0; req_seq = 0; req_ack = 0; req_want = 0; out_ready = 0;
        frame_no = 0; cur_flags = flags; sframe = 8'd7;
        cyc = 0; nw = 0; seen = 0; acked = 0; stuck = 0; quiet = 0; in_body = 0; bidx = 0; final_sent = 0;
        b_y = 0; b_x0 = 0; b_n = 0; b_cmd = 0;
        void'($urandom(seed));
        repeat (3) @(posedge clk);
        rst <= 0;
    end

    // Everything the DUT reads is assigned with <= on the rising edge: what is logged at an
    // edge is what the DUT sampled at it.
    always @(posedge clk) begin
        if (!rst) begin
            cyc = cyc + 1;
            // events of this cycle
            if (start) $fwrite(fout, "S %0d\n", cyc);
            if (wr_valid && wr_ready) begin
                $fwrite(fout, "W %0d %0d %0d\n", cyc, wr_x, wr_y);
                nw = nw + 1;
            end
            if (req_valid && req_ready)
                $fwrite(fout, "R %0d %0d %0d %0d\n", cyc, req_seq, req_ack, req_want);
            if (out_valid && !in_body) begin
                $fwrite(fout, "B %0d\n", cyc);
                in_body = 1;
                bidx = 0;
            end
            stuck = (out_valid || (wr_valid && wr_ready)) ? 0 : stuck + 1;
            if (out_valid && out_ready) begin
                $fwrite(fout, "O %0x %0d\n", out_data, out_last);
                // follow LINE frames: a row is seen when its last piece went out
                if (bidx == 0) b_cmd = out_data;
                if (bidx == 5) b_y = out_data;
                if (bidx == 6) b_y = b_y + 256 * out_data;
                if (bidx == 7) b_x0 = out_data;
                if (bidx == 8) b_x0 = b_x0 + 256 * out_data;
                if (bidx == 9) b_n = out_data;
                if (bidx == 10) b_n = b_n + 256 * out_data;
                bidx = bidx + 1;
                if (out_last) begin
                    in_body = 0;
                    if (b_cmd == 8'h88 && b_x0 + b_n == width && b_y + 1 > seen)
                        seen = b_y + 1;
                end
            end
            // the pixel source
            if (!wr_valid || wr_ready) begin
                if (nw < frame_no * width * height && ($urandom % 100) >= idle_pct) begin
                    wr_valid <= 1'b1;
                    wr_y   <= wrs[nw][55:40];
                    wr_x   <= wrs[nw][39:24];
                    wr_rgb <= wrs[nw][23:0];
                end else begin
                    wr_valid <= 1'b0;
                    wr_rgb   <= ~wr_rgb;
                end
            end
            // the host
            if (!req_valid || req_ready) begin
                req_valid <= 1'b0;
                if (seen >= height && !final_sent) begin
                    req_valid <= 1'b1;
                    req_seq   <= req_seq + 8'd1;
                    req_ack   <= height[15:0];
                    req_want  <= 16'hFFFF;
                    final_sent = 1;
                end else if (!final_sent && seen > acked && stuck > 64) begin
                    req_valid <= 1'b1;           // nothing moves: everything seen
                    req_seq   <= req_seq + 8'd1;
                    req_ack   <= seen[15:0];
                    req_want  <= 16'hFFFF;
                    acked = seen;
                    stuck = 0;
                end else if (!final_sent && seen - 1 > acked && ($urandom % 100) < 50) begin
                    req_valid <= 1'b1;           // the rows seen but the last one (so that a
                    req_seq   <= req_seq + 8'd1; // sent row stays in the window to be asked
                    req_ack   <= seen[15:0] - 16'd1;    // for again)
                    req_want  <= 16'hFFFF;
                    acked = seen - 1;
                end else if (!final_sent && cyc > 5 && ($urandom % 1000) < rq_pm) begin
                    lag = $urandom % 3;
                    req_valid <= 1'b1;
                    req_seq   <= req_seq + 8'd1;
                    req_ack   <= (seen > lag) ? seen - lag : 0;
                    r = $urandom % 10;
                    if (r < 5) req_want <= 16'hFFFF;
                    else if (r < 7) req_want <= (seen > 0) ? seen - 1 : 0;   // likely held
                    else req_want <= ((seen > 2) ? seen - 2 : 0) + ($urandom % (WINDOW + 3));
                end
            end
            out_ready <= ($urandom % 100) >= bp_pct;
            if (final_sent && !req_valid && req_ready && !active && !out_valid && !in_body)
                quiet = quiet + 1;
            else
                quiet = 0;
            // the frames: the first at cycle 2, each next one once the last is over
            start <= 1'b0;
            if (cyc == 2 || (quiet > 20 && frame_no < n_frames)) begin
                start <= 1'b1;
                sframe <= 8'd7 + frame_no[7:0];
                cur_flags = (frame_no == 0) ? flags : flags2;
                frame_no = frame_no + 1;
                seen = 0; acked = 0; stuck = 0; final_sent = 0; quiet = 0;
            end
            if (quiet > 20) begin
                $fwrite(fout, "E %0d %0d %0d %0d\n", pixels_out, lines_resent, frames, active);
                $fclose(fout);
                $finish;
            end
            if (cyc > 400 * n_wr + 20000) begin
                $fwrite(fout, "timeout\n");
                $fclose(fout);
                $finish;
            end
        end
    end
endmodule
