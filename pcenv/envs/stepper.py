"""Stepper factories: custom time integrators for the environments (``stepper_factory``).

By default an environment steps with the solver its scenario names (``solver.kind``, modal unless
an override says otherwise), built by :func:`pcenv.solver.build.make_stepper` with the scenario's
solver settings, as :func:`pcenv.simulate` does; a factory replaces that.

A factory is ``factory(system, dt_s, hht_alpha) -> stepper``; the stepper must offer
``reset(speed_kmh=None)`` (back to t = 0; a speed other than the system's re-solves the static
state, which is how the environments apply a new uplift too), ``step(extra_force)``, ``t_s`` and
the state vectors ``u``, ``v``, ``a``, ``lam_c`` and ``contact_normal`` (the unit normal at each
contact, the contact force's direction) of
:class:`pcenv.solver.reference.ReferenceStepper`, and raise :class:`pcenv.errors.SimulationError`
when a step fails. Factories must be module-level functions so that environments pickle. A stepper
may also offer ``step_pantographs(force_N)``, the step with an extra force on the pantographs' DOFs
only (as both solvers do): the environments then call it instead of ``step``, unless a subclass
or wrapper redefines ``step`` (or ``run``/``_run``) above it. With ``surface_irregularity`` the
environments need ``set_surface_profile(profile)`` too (both solvers have it): replace the
system's running-surface profile (a callable x_m -> height in m, or None) and reset to t = 0,
without rebuilding the catenary or the modes.
"""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

from pcenv.solver.modal import ModalStepper
from pcenv.solver.reference import ReferenceStepper
from pcenv.solver.system import CoupledSystem


class Stepper(Protocol):
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    lam_c: np.ndarray
    contact_normal: np.ndarray

    @property
    def t_s(self) -> float: ...

    def reset(self, speed_kmh: float | None = None) -> None: ...

    def step(self, extra_force: np.ndarray | None = None) -> None: ...


StepperFactory = Callable[[CoupledSystem, float, float], Stepper]


def reference_stepper(system: CoupledSystem, dt_s: float, hht_alpha: float) -> ReferenceStepper:
    """The reference HHT-alpha solver (exact active sets; about 1.2-2.7 ms per step at 0.5 m mesh)."""
    return ReferenceStepper(system, dt_s, hht_alpha)


def modal_stepper(system: CoupledSystem, dt_s: float, hht_alpha: float) -> ModalStepper:
    """The modal (fast) solver with its default settings (modes to 250 Hz, residual flexibility),
    what the environments use by default (through :func:`pcenv.solver.build.make_stepper`, which also
    applies ``solver.*`` overrides). Modal models are cached on disk, so only the first system of a
    catenary (per tension level) pays for the modes."""
    return ModalStepper(system, dt_s, hht_alpha)
