"""Virtual test bench: a parametric gyro model and drivers for the 11 procedures of clause 5."""
