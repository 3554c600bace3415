"""A pantograph whose static plus aerodynamic uplift is scaled (training perturbations)."""

from __future__ import annotations

from pcenv.pantograph.base import Pantograph

_SCALED_CLASSES: dict = {}


def scaled_uplift(pantograph: Pantograph, uplift_scale: float = 1.0) -> Pantograph:
    """The pantograph with its static plus aerodynamic uplift times ``uplift_scale``.

    The object becomes an instance of a subclass of its own class that overrides ``uplift_N``
    only, so every other behaviour of the model (contact geometry, sensors, friction) is kept.
    ``uplift_scale`` may be changed later; call ``CoupledSystem.set_speed`` afterwards.
    """
    base = type(pantograph)
    cls = _SCALED_CLASSES.get(base)
    if cls is None:
        def uplift_N(self, speed_kmh: float) -> float:
            return self.uplift_scale * base.uplift_N(self, speed_kmh)

        cls = type(f"ScaledUplift{base.__name__}", (base,), {"uplift_N": uplift_N, "__module__": __name__})
        _SCALED_CLASSES[base] = cls
    pantograph.__class__ = cls
    pantograph.uplift_scale = float(uplift_scale)
    return pantograph
