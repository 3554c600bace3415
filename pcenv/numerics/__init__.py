"""Shared numerics at the bottom of the package: beam and bar element matrices, the exact
piecewise-linear interface solve (active set) and the banded SPD factorisation. They import nothing
of pcenv but its errors, so the catenary, the pantographs and the solvers all build on them."""
