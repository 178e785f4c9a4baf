"""sympy.factor with a fixed random state.

sympy's multivariate factorisation (Wang's algorithm) draws evaluation points from sympy's own random generator,
which is seeded from the operating system at import. A factorisation is unique, so the answer never depends on the
draws, but its time does, and it depends on whatever else drew from the generator first. In one CI run a single
call on a 3×3 minor spent over 20 minutes, where it usually takes under a second. Here every call starts from the
same state, and the state is put back afterwards, so the time is a property of the expression alone.
"""

from __future__ import annotations

import sympy
from sympy.core import random as sympy_random

__all__ = ["factor", "FACTOR_SEED"]

#: the state every factorisation starts from
FACTOR_SEED = 0


def factor(expr, *generators, **options):
    state = sympy_random.rng.getstate()
    sympy_random.rng.seed(FACTOR_SEED)
    try:
        return sympy.factor(expr, *generators, **options)
    finally:
        sympy_random.rng.setstate(state)
