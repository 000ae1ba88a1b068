"""The link to an rtunit device.

- rtunit.link.protocol: the wire protocol and scene-memory layout, from fw/protocol.toml
- rtunit.link.device: the device driver (one transport, ``serial.serial_for_url``)
- rtunit.link.simulator: the simulated board (Verilator) behind a TCP serial bridge
- rtunit.link.reliability: link-fault trials and docs/reliability.md
- rtunit.link.fuzz: hostile input for the device
"""
