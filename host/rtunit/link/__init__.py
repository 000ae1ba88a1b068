"""The devices a session holds (docs/architecture.md, "Host layers").

- rtunit.link.device: the device driver (one transport, ``serial.serial_for_url``)
- rtunit.link.simulator: the simulated board (Verilator) behind a TCP serial bridge

The wire protocol is :mod:`rtunit.protocol`.
"""
