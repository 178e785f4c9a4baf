"""Cut a box to one period of each coordinate a matrix function repeats in.

If Q(θ + T·e_k) = S Q(θ) S for every θ, with S a constant diagonal matrix of signs (S = I for plain periodicity),
then Q at θ + T·e_k has the same eigenvalues as Q at θ. So the eigenvalues of Q over a box side [a, b] with
b − a ≥ T are those over [a, a + T]: a cover of sup λmax(Q) need not cover a joint's second turn. The UR5's
joints turn over [−2π, 2π], so the cut halves four of its inertia matrix's five sides.

Two proofs of the period are used, both exact:

* structural: Q with θ_k replaced by θ_k + 2π is the same expression (sympy folds cos(x + 2π) to cos(x) as it
  builds the expression), so T = 2π with S = I;
* from Q's Fourier form (``certify.trig_eigen_cover.trig_form``), when the caller has it: with g the greatest common
  divisor of θ_k's multipliers in the basis functions whose coefficient is not exactly zero, T = 2π/g with S = I;
  and T = π/g when signs s_i exist with s_i s_j = (−1)^(m/g) on every nonzero coefficient of (i, j) and every
  basis function with multiplier m of θ_k (shifting θ_k by π/g turns cos(mθ_k) into (−1)^(m/g) cos(mθ_k)).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from math import gcd

import numpy as np
import sympy

from lyapcert.certify.region import Box

__all__ = ["OnePeriod", "one_period_box"]


@dataclass(frozen=True)
class OnePeriod:
    box: Box
    periods: dict  # coordinate name -> the period its side was cut to, as text ("2*pi", "pi, with signs [1, -1]")


def _sign_pattern(nonzero: np.ndarray, flips: np.ndarray):
    """Signs s (s_0 = 1) with s_i s_j = −1 exactly where a basis function that flips sign has a nonzero (i, j)
    coefficient, and +1 where one that keeps its sign has: ``nonzero`` (basis, n, n), ``flips`` (basis,) bools.
    None when no signs do."""
    n = nonzero.shape[1]
    need_minus = np.any(nonzero[flips], axis=0)
    need_plus = np.any(nonzero[~flips], axis=0)
    if np.any(need_minus & need_plus):
        return None
    for rest in product((1, -1), repeat=n - 1):
        s = np.array((1,) + rest)
        outer = np.outer(s, s)
        if not np.any(need_minus & (outer == 1)) and not np.any(need_plus & (outer == -1)):
            return s
    return None


def _period_from_form(form, k: int, nonzero: np.ndarray, used: np.ndarray):
    """(T, signs or None) for coordinate k from the Fourier form, or None when θ_k does not appear; ``used`` marks
    the basis functions with a nonzero coefficient."""
    multipliers = [int(m) for m in form.multipliers[used, k]]
    g = 0
    for m in multipliers:
        g = gcd(g, m)
    if g == 0:
        return None
    flips = np.array([(m // g) % 2 == 1 for m in form.multipliers[:, k].astype(int)]) & used
    signs = _sign_pattern(nonzero & used[:, None, None], flips)
    if signs is not None:
        return sympy.pi / g, signs
    return 2 * sympy.pi / g, None


def _at_least(length, period) -> bool:
    try:
        return bool(sympy.Ge(length, period))
    except TypeError:  # undecidable comparison: keep the side whole
        return False


def one_period_box(matrix, box: Box, form=None) -> OnePeriod:
    """The box with every side that spans a period of ``matrix`` cut to one period starting at its lower end;
    ``form`` is the matrix's trigonometric form over ``box.symbols`` (or None: only the structural 2π test)."""
    matrix = sympy.Matrix(matrix)
    lower, upper = list(box.lower), list(box.upper)
    periods = {}
    if form is not None:
        nonzero = ((form.coefficients.lo != 0) | (form.coefficients.hi != 0)).reshape(-1, form.n, form.n)
        used = nonzero.reshape(nonzero.shape[0], -1).any(axis=1)
    for k, x in enumerate(box.symbols):
        found = _period_from_form(form, k, nonzero, used) if form is not None else None
        if found is None and matrix.xreplace({x: x + 2 * sympy.pi}) == matrix:
            found = (2 * sympy.pi, None)
        if found is None:
            continue
        period, signs = found
        if _at_least(upper[k] - lower[k], period) and not _at_least(period, upper[k] - lower[k]):
            upper[k] = lower[k] + period
            periods[str(x)] = str(period) + ("" if signs is None or np.all(signs == 1)
                                             else f", with signs {signs.tolist()}")
    return OnePeriod(Box(tuple(box.symbols), tuple(lower), tuple(upper)), periods)
