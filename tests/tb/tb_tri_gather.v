`timescale 1ns/1ps
`default_nettype none
// tb_tri_gather: rt_tri_gather between a triangle-request stream and two record memory models:
// index records (one request at a time, random stalls, answered 1..LAT cycles later) and
// vertices (up to 4 requests outstanding, random stalls, each answered 1..LAT cycles after it
// was accepted - so out of request order - with its tag).
//
// Input lines (32 bits): {gap[7:0], tag[3:0], index[19:0]}: request triangle record index
// with that tag after gap idle cycles. Memory files: imem (NTRI lines of TRI_IWORDS*32 bits),
// vmem (NVTX lines of VTX_WORDS*32 bits). The upstream response is taken on a random
// (100 - bp) percent of cycles. Output: one line per response, "{tag} {record hex}", then
// "maxv M" (the most vertex requests outstanding at once), "cycles N"; "timeout" if the run
// stalls. Plusargs: in, imem, vmem, out, n, seed, bp.
module tb_tri_gather;
    parameter integer NTRI = 256;
    parameter integer NVTX = 256;
    parameter integer LAT  = 12;
    `include "rt_protocol.vh"
    localparam integer IDX_W = 20, VIW = 20, TAG_W = 4;
    localparam integer TREC_W = TRI_WORDS * 32, IREC_W = TRI_IWORDS * 32;
    localparam integer VREC_W = VTX_WORDS * 32;
    localparam integer MAXN = 1 << 14;

    reg clk = 1'b0;
    always #5 clk = ~clk;
    reg rst = 1'b1;

    reg              rq_valid = 1'b0;
    reg [IDX_W-1:0]  rq_index = 0;
    reg [TAG_W-1:0]  rq_tag = 0;
    wire             rq_ready, rs_valid;
    reg              rs_ready = 1'b0;
    wire [TREC_W-1:0] rs_data;
    wire [TAG_W-1:0] rs_tag;
    wire             iq_valid, iq_tag, is_ready, vq_valid, vs_ready;
    reg              iq_ready = 1'b0, is_valid = 1'b0, vq_ready = 1'b0, vs_valid = 1'b0;
    wire [IDX_W-1:0] iq_index;
    reg [IREC_W-1:0] is_data = 0;
    wire [VIW-1:0]   vq_index;
    wire [1:0]       vq_tag;
    reg [VREC_W-1:0] vs_data = 0;
    reg [1:0]        vs_tag = 0;

    rt_tri_gather #(.IDX_W(IDX_W), .VTX_IDX_W(VIW), .TAG_W(TAG_W), .TREC_W(TREC_W),
                    .IREC_W(IREC_W), .VREC_W(VREC_W)) dut (
        .clk(clk), .rst(rst),
        .req_valid_i(rq_valid), .req_ready_o(rq_ready), .req_index_i(rq_index),
        .req_tag_i(rq_tag), .resp_valid_o(rs_valid), .resp_ready_i(rs_ready),
        .resp_data_o(rs_data), .resp_tag_o(rs_tag),
        .ireq_valid_o(iq_valid), .ireq_ready_i(iq_ready), .ireq_index_o(iq_index),
        .ireq_tag_o(iq_tag), .iresp_valid_i(is_valid), .iresp_ready_o(is_ready),
        .iresp_data_i(is_data), .iresp_tag_i(1'b0),
        .vreq_valid_o(vq_valid), .vreq_ready_i(vq_ready), .vreq_index_o(vq_index),
        .vreq_tag_o(vq_tag), .vresp_valid_i(vs_valid), .vresp_ready_o(vs_ready),
        .vresp_data_i(vs_data), .vresp_tag_i(vs_tag));

    reg [31:0]       stim [0:MAXN-1];
    reg [IREC_W-1:0] imem [0:NTRI-1];
    reg [VREC_W-1:0] vmem [0:NVTX-1];
    reg [1023:0] in_path, imem_path, vmem_path, out_path;
    integer n, seed, bp, fd, idx, gap, cycle, nresp, tail, maxv, nv, k, pick;
    // index memory: one request
    reg              ipend = 1'b0;
    reg [IDX_W-1:0]  ipend_idx;
    integer          iwait;
    // vertex memory: 4 slots
    reg              vpend [0:3];
    reg [VIW-1:0]    vpidx [0:3];
    reg [1:0]        vptag [0:3];
    integer          vwait [0:3];

    initial begin
        if (!$value$plusargs("in=%s", in_path)) $fatal(1, "+in= missing");
        if (!$value$plusargs("imem=%s", imem_path)) $fatal(1, "+imem= missing");
        if (!$value$plusargs("vmem=%s", vmem_path)) $fatal(1, "+vmem= missing");
        if (!$value$plusargs("out=%s", out_path)) $fatal(1, "+out= missing");
        if (!$value$plusargs("n=%d", n)) n = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("bp=%d", bp)) bp = 0;
        $readmemh(in_path, stim, 0, n - 1);
        $readmemh(imem_path, imem);
        $readmemh(vmem_path, vmem);
        fd = $fopen(out_path, "w");
        for (k = 0; k < 4; k = k + 1) vpend[k] = 1'b0;
        idx = 0; cycle = 0; nresp = 0; tail = 0; maxv = 0;
        gap = (n > 0) ? stim[0][31:24] : 0;
        repeat (3) @(posedge clk);
        rst <= 1'b0;
    end

    always @(posedge clk) begin
        if (!rst) begin
            cycle = cycle + 1;
            // index memory
            if (is_valid && is_ready) is_valid <= 1'b0;
            if (iq_valid && iq_ready) begin
                if (ipend || is_valid) $fatal(1, "second index request outstanding");
                ipend = 1'b1;
                ipend_idx = iq_index;
                iwait = 1 + ($unsigned($random(seed)) % LAT);
            end else if (ipend && !is_valid) begin
                iwait = iwait - 1;
                if (iwait <= 0) begin
                    is_valid <= 1'b1;
                    is_data  <= imem[ipend_idx];
                    ipend = 1'b0;
                end
            end
            iq_ready <= ($unsigned($random(seed)) % 100) >= bp;
            // vertex memory: answer the slot whose wait ran out (any order)
            if (vs_valid && vs_ready) vs_valid <= 1'b0;
            pick = -1;
            for (k = 0; k < 4; k = k + 1) begin
                if (vpend[k]) begin
                    if (vwait[k] > 0) vwait[k] = vwait[k] - 1;
                    if (vwait[k] == 0 && pick < 0) pick = k;
                end
            end
            if (pick >= 0 && (!vs_valid || vs_ready)) begin
                vs_valid <= 1'b1;
                vs_data  <= vmem[vpidx[pick]];
                vs_tag   <= vptag[pick];
                vpend[pick] = 1'b0;
            end
            if (vq_valid && vq_ready) begin
                pick = -1;
                for (k = 0; k < 4; k = k + 1) if (!vpend[k] && pick < 0) pick = k;
                if (pick < 0) $fatal(1, "more than 4 vertex requests outstanding");
                vpend[pick] = 1'b1;
                vpidx[pick] = vq_index;
                vptag[pick] = vq_tag;
                vwait[pick] = 1 + ($unsigned($random(seed)) % LAT);
            end
            nv = 0;
            for (k = 0; k < 4; k = k + 1) if (vpend[k]) nv = nv + 1;
            if (nv > maxv) maxv = nv;
            vq_ready <= ($unsigned($random(seed)) % 100) >= bp;
            // upstream
            if (rs_valid && rs_ready) begin
                $fwrite(fd, "%0x %0x\n", rs_tag, rs_data);
                nresp = nresp + 1;
            end
            rs_ready <= ($unsigned($random(seed)) % 100) >= bp;
            if (rq_valid && rq_ready) begin
                idx = idx + 1;
                gap = (idx < n) ? stim[idx][31:24] : 0;
                rq_valid <= 1'b0;
            end else if (!rq_valid && idx < n) begin
                if (gap > 0) begin
                    gap = gap - 1;
                end else begin
                    rq_valid <= 1'b1;
                    rq_index <= stim[idx][IDX_W-1:0];
                    rq_tag   <= stim[idx][23:20];
                end
            end
            if (idx >= n && nresp == n) begin
                tail = tail + 1;
                if (tail == 20) begin
                    $fwrite(fd, "maxv %0d\ncycles %0d\n", maxv, cycle);
                    $fclose(fd);
                    $finish;
                end
            end
            if (cycle > 10_000 + 200 * n) begin
                $fwrite(fd, "timeout\n");
                $fclose(fd);
                $finish;
            end
        end
    end

    // verilator lint_off UNUSEDSIGNAL
    wire unused_ok = &{1'b0, iq_tag};
    // verilator lint_on UNUSEDSIGNAL
endmodule
`default_nettype wire
