"""What every solver returns: the records of a run, one row per recorded instant.

:func:`mechsim.analysis.simulate.simulate` turns them into named signals through the system's own
``signals(time, x, w, modes)`` and the controller's. A system that brings its own integrator (a
multibody DAE) offers ``integrate(controller, *, duration, reference, disturbances, x0, solver,
output_step, name, progress) -> Records``; the analysis then calls it instead of choosing a solver.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Records:
    """A run's records: ``time`` (k,) [s]; ``x`` (k, states) in the system's state order, or any
    layout its ``signals`` reads; ``w`` (k, inputs) the inputs held from each instant on;
    ``modes`` (k, elements); ``internals`` (k, len(INTERNALS)) of the controller;
    ``reference`` (k, 3) value, rate and acceleration of the reference."""

    time: np.ndarray
    x: np.ndarray
    w: np.ndarray
    modes: np.ndarray
    internals: np.ndarray
    reference: np.ndarray
    steps: int  # samples, or right-hand-side evaluations of a variable-step solver
    events: int
    method: str
    integration_seconds: float  # of the wall time, the part spent integrating
    substeps: int | None = None  # RK4 sub-steps per sample
    modes_built: int = 0  # element modes whose exact hold maps this run built
    notes: tuple[str, ...] = field(default=())
