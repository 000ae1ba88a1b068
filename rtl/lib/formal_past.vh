// formal_past.vh: the start of a module's formal properties (SymbiYosys, inside `ifdef
// FORMAL): f_past_valid is low in the first cycle only, and that cycle is assumed to reset,
// so the properties may look at $past and start from the reset state. Include it at the top
// of the module's `ifdef FORMAL section (and list it in the .sby's [files]).
reg f_past_valid = 1'b0;
always @(posedge clk) f_past_valid <= 1'b1;
always @* if (!f_past_valid) assume(rst);
