"""rtunit: host software and bit-exact golden model for the rtunit FPGA ray-tracing unit."""

__version__ = "0.1.0"
