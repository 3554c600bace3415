"""The modal solver, one module per part:

- ``stepper``: :class:`ModalStepper` (set-up, state, records) and :func:`integrate_modal`;
- ``kernel``: the compiled step (numba), built on ``ops`` (passes over the modes, small dense
  solves) and ``contact`` (where each collector touches the wire and the strip);
- ``model`` and ``basis``: the modal model of a catenary (modes below the cut-off, residual
  flexibility, kept rows of the mode shapes) and the eigen-solution behind it, cached on disk;
- ``propagator``: the closed-form (and HHT-alpha) step coefficients of modes and pantographs;
- ``surface``: the strips' running-surface tables.

The formulation is in ``stepper``'s docstring and docs/solver.md.
"""

from pcenv.solver.modal.stepper import ModalStepper, integrate_modal, modal_model_for

__all__ = ["ModalStepper", "integrate_modal", "modal_model_for"]
