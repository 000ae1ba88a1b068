"""What the device costs: measurements and the generated docs.

- rtunit.measure.bench: the saturated core benchmark (``rtunit bench``, docs/performance.md)
- rtunit.measure.boardreport: FPGA builds of the boards (docs/boards.md)
- rtunit.measure.accuracy: what accuracy costs in time (``make report``, docs/accuracy.md)
- rtunit.measure.numerics: hard numerical cases (``make test-numerics``, docs/numerics.md)
- rtunit.measure.effects: the figures of docs/effects.md; rtunit.measure.plan: ``render --plan``
- rtunit.measure.reliability: link-fault trials and docs/reliability.md;
  rtunit.measure.fuzz: hostile input for the device (both on rtunit.measure.linksetup's board)
"""
