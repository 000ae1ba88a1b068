// SDR SDRAM timings of the ULX3S's chip, in ns: the defaults of sdram_ctrl (what it gives)
// and of sim/sdram_model.v (what it checks). Source: Alliance Memory AS4C32M16SB datasheet,
// Rev 1.0 (June 2016), Table 16, speed grade -7 (the slower grade, so both grades are met).
`ifndef SDRAM_TIMING_VH
`define SDRAM_TIMING_VH
`define SDRAM_T_RCD_NS   21       // ACT -> READ/WRITE, same bank
`define SDRAM_T_RP_NS    21       // PRE -> ACT/REF, same bank
`define SDRAM_T_RAS_NS   42       // ACT -> PRE, same bank
`define SDRAM_T_RAS_MAX_NS 120000 // longest a row may stay open
`define SDRAM_T_RC_NS    63       // ACT -> ACT, same bank
`define SDRAM_T_RRD_NS   14       // ACT -> ACT, other bank
`define SDRAM_T_WR_NS    14       // last write data -> PRE
`define SDRAM_T_RFC_NS   63       // REF -> any command
`define SDRAM_T_MRD_NS   14       // mode register set -> any command
`define SDRAM_T_REFI_NS  7800     // refresh interval (8192 refreshes per 64 ms)
`define SDRAM_T_INIT_NS  200000   // power-up: NOPs before the first command
// The command pins as one bus, sdram_cmd_o of sdram_ctrl, rt_scene_sdram and rtunit_top (the
// board top and the SDRAM models of the tests take it apart), LSB first:
//   cke, wen, casn, rasn, csn, ba[BANK_W], a[ROW_W], dqm[2]   (ROW_W + BANK_W + 7 bits)
// i.e. {dqm, a, ba, csn, rasn, casn, wen, cke}; SDRAM_CMD_W is its width for the ULX3S's chip
// (ROW_W 13, BANK_W 2), the geometry rt_scene_sdram and rtunit_top use.
`define SDRAM_CMD_W      22
`endif
