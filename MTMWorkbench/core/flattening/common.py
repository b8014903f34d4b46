"""Constants every stage of the flattening shares: the stage name of its errors, the
tie tolerance and the stall window of the solvers."""

STAGE = "flatten"
STALL_WINDOW = 10
# Lengths closer than this times the piece's size are ties (decided by index, not by
# rounding); areas below this times their 3D area are collapsed.
TIE_TOLERANCE = 1e-9
