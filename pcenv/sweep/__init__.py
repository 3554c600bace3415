"""Parameter sweeps over a scenario (``pcenv sweep``): the grid, the runs, the results table."""

from pcenv.sweep.grid import Axis, parse_axis, parse_grid
from pcenv.sweep.run import BACKENDS, SweepInterrupted, SweepOutcome, build_cases, sweep

__all__ = ["Axis", "BACKENDS", "SweepInterrupted", "SweepOutcome", "build_cases", "parse_axis", "parse_grid", "sweep"]
