"""Float enclosures of sin, cos, exp and log at arrays of float points, vectorised, assuming nothing of a math
library: the model is IEEE-754 double arithmetic rounding to nearest (u = 2⁻⁵³), as for certify.interval.

Reduction. A point with |x| ≤ DENSE_LIMIT is split as x = c + d, c = k·2⁻⁷ the nearest multiple of 2⁻⁷, |d| ≤ 2⁻⁸.
sin, cos and exp at c come from tables of arb balls (certify.arb_elementary: a value â and a bound e with
|â − f(c)| ≤ e, proved by FLINT), filled as grid points are met. At d, Taylor polynomials of low degree go by
Horner's rule; sin x = sin c·cos d + cos c·sin d, cos x = cos c·cos d − sin c·sin d, exp x = exp c·exp d. The
enclosure is the computed value ± a bound on every error below, rounded outwards. Points beyond DENSE_LIMIT, and
log everywhere, are arb balls of their own (arb_elementary.point_enclosures).

The reduction is exact. k = rint(128x) and c = k·2⁻⁷ are scalings by powers of 2. If k = 0, d = x. Otherwise
|x| ≥ 2⁻⁸; if ulp(x) ≤ 2⁻⁷, x and c are multiples of ulp(x), so is x − c, and |x − c| ≤ 2⁻⁸ ≤ 2⁵²·ulp(x): the
difference is a double, computed exactly; if ulp(x) > 2⁻⁷, 128x is an integer, c = x and d = 0.

The error bounds. Horner's rule on a polynomial of degree n errs by at most γ₂ₙ Σ|aᵢ||t|ⁱ, γₖ = ku/(1 − ku)
(Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., (5.3)); the float coefficients 1/i! are within a
relative u of theirs. With z = fl(d²) = d²(1 + θ), |θ| ≤ u, z ≤ 2⁻¹⁶:

- cos d ≈ C = Horner of 1 − z/2 + z²/24: (γ₄(1 + u) + u)·1.00001 ≤ 5.01u; z's rounding moves the polynomial by
  ≤ 0.51u·2⁻¹⁶; the Taylor remainder is ≤ d⁶/720 ≤ 2⁻⁴⁸/720 < 0.05u. So |C − cos d| ≤ 6u.
- sin d ≈ S = fl(d·(Horner of 1 − z/6 + z²/120)): ≤ 5.02u in the polynomial, u more in the product, remainder
  |d|⁷/5040 < 0.01u|d|. So |S − sin d| ≤ 7u|d|.
- f = a₁·cos d + a₂·sin d, with (a₁, a₂) = (sin c, cos c) for sin and (cos c, −sin c) for cos, |âᵢ − aᵢ| ≤ eᵢ:
  Y = fl(fl(â₁C) + fl(â₂S)) errs by at most u(|P₁| + |P₂|) + u|â₁||C| + u|â₂||S| + 6u|â₁| + e₁ + 7u|d||â₂| + e₂|d|
  ≤ 10u(|â₁| + |â₂||d|) + e₁ + e₂|d| =: b.
- exp d ≈ E = Horner of Σᵢ₌₀⁶ dⁱ/i!: (γ₁₂(1 + u) + u)·e^(2⁻⁸) ≤ 13.1u, remainder e^(2⁻⁸)·2⁻⁵⁶/5040 < 0.001u, so
  |E − exp d| ≤ 13.2u; Y = fl(â·E) errs by at most u|â|(1.004 + 13.2u) + 13.2u|â| + 1.004e ≤ 15u|â| + 1.01e =: b.

Rounding Y ∓ b outwards. fl(Y − B) ≤ Y − B + u(|Y| + B) + 2⁻¹⁰⁷⁵, and |Y| ≤ (1 + 10u)(|â₁| + |â₂||d|) (for exp,
|Y| ≤ 1.0041|â|): taking 13u for 10u (19u for 15u) in the bound B pays for u|Y| with room, so fl(Y − B) ≤ Y − b and
fl(Y + B) ≥ Y + b with no nextafter. The part of B fixed by the grid point (13u|â₁| + e₁, and 13u|â₂| + e₂ to be
multiplied by |d|; for exp all of it) is kept in the table beside â, enlarged by 2⁻²⁰ relative (MARGIN) and TINY
absolute. MARGIN pays for evaluating B in floats (a few operations on nonnegative terms) and for the u·B above; TINY
for underflow, which only meets terms in d far below u against sums near 1 (2⁻¹⁰⁷⁵ each), and for the float value
of a bound at a subnormal argument.
"""

from __future__ import annotations

import numpy as np

from lyapcert.certify.arb_elementary import clear_store, point_enclosures, values_and_errors

__all__ = ["sin_cos_enclosure", "exp_enclosure", "log_enclosure", "forget_values", "DENSE_LIMIT", "EXP_UNDERFLOW",
           "EXP_OVERFLOW"]

#: |x| up to which arguments are reduced to the grid of 2⁻⁷; beyond, each point is an arb ball of its own
DENSE_LIMIT = 64.0
#: exp(EXP_UNDERFLOW) is below the smallest positive double and exp(EXP_OVERFLOW) above the largest (tested in arb)
EXP_UNDERFLOW, EXP_OVERFLOW = -746.0, 709.79
_SCALE = 128.0  # 2⁷
_OFFSET = int(DENSE_LIMIT * _SCALE)
_U = 2.0 ** -53
_TINY = 2.0 ** -1060
_MARGIN = 1 + 2.0 ** -20

_C6, _C24, _C120, _C720 = 1 / 6, 1 / 24, 1 / 120, 1 / 720  # within a relative u of 1/i!, as the bounds allow

# per grid point k/128 (index k + _OFFSET): value and allowance (_fill) of sin, cos and exp, NaN until needed
_TABLES = {name: np.full((2 * columns, 2 * _OFFSET + 1), np.nan) for name, columns in (("sin_cos", 2), ("exp", 1))}
# the previous points and their enclosure (read-only): sin and cos of one angle are asked for one after the other
_last_sin_cos: tuple = (None, None)


def forget_values() -> None:
    """Empty the tables and stores of arb values, as in a fresh process (they are proved either way: this only
    costs their recomputation)."""
    global _last_sin_cos
    for table in _TABLES.values():
        table.fill(np.nan)
    _last_sin_cos = (None, None)
    clear_store()


def sin_cos_enclosure(points) -> np.ndarray:
    """(sin lower, sin upper, cos lower, cos upper) at float points: a read-only array (4, *shape); [-1, 1] at
    an infinite or NaN point."""
    global _last_sin_cos
    points = np.asarray(points, dtype=float)
    last_points, last_bounds = _last_sin_cos
    if last_points is not None and last_points.shape == points.shape and (last_points == points).all():
        return last_bounds
    bounds = _split(points, "sin_cos", _reduced_sin_cos)
    bounds.flags.writeable = False
    _last_sin_cos = (points.copy(), bounds)
    return bounds


def exp_enclosure(points) -> np.ndarray:
    """(lower, upper) of exp at finite float points (NaN elsewhere): an array (2, *shape), the lower end never
    negative."""
    points = np.asarray(points, dtype=float)
    if points.size and -DENSE_LIMIT <= points.min() and points.max() <= DENSE_LIMIT:
        return _reduced_exp(points)  # never below e⁻⁶⁴/2 there
    # beyond these arb's balls are unbounded; exp is increasing, exp(UNDERFLOW) < 2⁻¹⁰⁷⁴ and exp(OVERFLOW) exceeds
    # the largest double, so the enclosure there, with 0 below and ∞ above, holds further out
    below, above = points < EXP_UNDERFLOW, points > EXP_OVERFLOW
    bounds = _split(np.clip(points, EXP_UNDERFLOW, EXP_OVERFLOW), "exp", _reduced_exp)
    bounds[0] = np.where(below, 0.0, np.maximum(bounds[0], 0.0))
    bounds[1] = np.where(above, np.inf, bounds[1])
    return bounds


def log_enclosure(points) -> np.ndarray:
    """(lower, upper) of the natural logarithm at finite positive float points: an array (2, *shape)."""
    return point_enclosures("log", points)


def _split(points: np.ndarray, function: str, reduced) -> np.ndarray:
    if points.size and -DENSE_LIMIT <= points.min() and points.max() <= DENSE_LIMIT:
        return reduced(points)
    dense = np.abs(points) <= DENSE_LIMIT
    far = ~dense & np.isfinite(points)
    out = np.empty((4 if function == "sin_cos" else 2,) + points.shape)
    out[:, dense] = reduced(points[dense])
    out[:, far] = point_enclosures(function, points[far])
    if function == "sin_cos":
        out[:, far] = np.clip(out[:, far], -1.0, 1.0)
        out[0::2, ~(dense | far)], out[1::2, ~(dense | far)] = -1.0, 1.0  # sin and cos of ±inf or NaN: anything
    else:
        out[:, ~(dense | far)] = np.nan
    return out


def _grid(points: np.ndarray, function: str):
    """d = x − c exactly, and the table's rows at c (filled from arb where first met)."""
    k = np.rint(points * _SCALE)
    d = points - k / _SCALE
    index = k.astype(np.intp) + _OFFSET
    table = _TABLES[function]
    rows = np.take(table, index, axis=1)
    if np.isnan(rows[0]).any():
        _fill(table, function, np.unique(index[np.isnan(rows[0])]))
        rows = np.take(table, index, axis=1)
    return d, rows


def _fill(table: np.ndarray, function: str, missing: np.ndarray) -> None:
    """Rows (value â, allowance A) at the grid points ``missing``: A is the part of the bound that is fixed by
    the grid point, 13u|â| + e for sin and cos, 19u|â| + 1.01e for exp, with TINY and MARGIN."""
    own = {"sin_cos": 13 * _U, "exp": 19 * _U}[function]
    table_error = {"sin_cos": 1.0, "exp": 1.01}[function]
    columns = values_and_errors(function, [(int(i) - _OFFSET) / _SCALE for i in missing])
    for j, (value, error) in enumerate(columns):
        table[2 * j + 1, missing] = (own * np.abs(value) + table_error * error + _TINY) * _MARGIN
        table[2 * j, missing] = value  # last: a row is in use once its value is there


def _outward(value, bound):
    # the subtractions' own rounding is inside the bound (13u and 19u, MARGIN and TINY: see the module's text)
    return value - bound, value + bound


def _reduced_sin_cos(points: np.ndarray) -> np.ndarray:
    d, (sin_c, sin_a, cos_c, cos_a) = _grid(points, "sin_cos")
    z = d * d
    cos_d = 1.0 + z * (-0.5 + z * _C24)
    sin_d = d * (1.0 + z * (-_C6 + z * _C120))
    abs_d = np.abs(d)
    # sin x = sin c·cos d + cos c·sin d, within A_sin + A_cos·|d|; cos x = cos c·cos d − sin c·sin d, within
    # A_cos + A_sin·|d|
    sin_lower, sin_upper = _outward(sin_c * cos_d + cos_c * sin_d, sin_a + cos_a * abs_d)
    cos_lower, cos_upper = _outward(cos_c * cos_d - sin_c * sin_d, cos_a + sin_a * abs_d)
    return np.clip(np.stack([sin_lower, sin_upper, cos_lower, cos_upper]), -1.0, 1.0)


def _reduced_exp(points: np.ndarray) -> np.ndarray:
    d, (exp_c, exp_a) = _grid(points, "exp")
    exp_d = 1.0 + d * (1.0 + d * (0.5 + d * (_C6 + d * (_C24 + d * (_C120 + d * _C720)))))
    return np.stack(_outward(exp_c * exp_d, exp_a))
