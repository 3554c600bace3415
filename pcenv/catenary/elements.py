"""The wires' element matrices: the shared beam and bar elements of :mod:`pcenv.numerics.beam`."""

from pcenv.numerics.beam import (  # noqa: F401
    bar_mass,
    bar_stiffness,
    bending_stiffness,
    consistent_load,
    consistent_mass,
    geometric_stiffness,
    hermite,
    hermite_slope,
)
