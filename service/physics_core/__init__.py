"""Physics Core: what the robot actually did, estimated on a coprocessor.

The package is laid out in the order data flows through it:

- ``core``: the pure pipeline (samples in, estimates out; no NetworkTables, no clock, no I/O).
- ``models``, ``identification``, ``diagnostics``, ``planning``, ``mismatch``, ``simulation``:
  the physics beside the core, just as pure.
- ``adapters``: the edges (NetworkTables in and out, recordings in and out, wpimath conversions).
- ``tools``: the programs that wire them (daemon, demo, sim, replay, validate, mismatch, identify).
"""

__version__ = "0.1.0"
