"""What the device costs: measurements and the generated docs.

- rtunit.measure.bench: the saturated core benchmark (``rtunit bench``, docs/performance.md)
- rtunit.measure.boardreport: FPGA builds of the boards (docs/boards.md)
- rtunit.measure.accuracy: what accuracy costs in time (``make report``, docs/accuracy.md)
- rtunit.measure.numerics: hard numerical cases (``make test-numerics``, docs/numerics.md)
"""
