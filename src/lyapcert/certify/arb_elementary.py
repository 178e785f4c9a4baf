"""sin, cos, exp and log at float points as arb balls of python-flint, whose radii FLINT proves, turned into floats.

A math library (the libm or SIMD kernels behind numpy's sin and exp) documents its accuracy but proves nothing
about it, and it differs from machine to machine. Here each value is an arb ball at WORKING_BITS, and becomes
floats outward: ``float()`` of an exact arb value is a faithful rounding (FLINT's arf_get_d rounds correctly, to
nearest or towards zero as the python-flint version has it, overflow included), so one ``nextafter`` past it lies
on the far side of the exact value; adding and subtracting a radius are IEEE operations, widened by one ulp more.

``point_enclosures`` encloses at arbitrary points, one ball per distinct point, kept per process (a point of a
bisection cover recurs in every cell that shares it); ``values_and_errors`` gives the table entries that
``certify.elementary`` reduces its arguments to.
"""

from __future__ import annotations

import flint
import numpy as np

__all__ = ["point_enclosures", "values_and_errors", "outward_floats", "directed_floats", "clear_store",
           "FUNCTIONS", "WORKING_BITS"]

#: a few bits above a double's 53: the ball's own radius then stays below the ulp its conversion adds
WORKING_BITS = 64
#: distinct points kept per function before the store starts afresh (about 200 bytes each)
STORE_LIMIT = 1 << 16

_INF = np.inf

#: name -> (the arb functions, evaluated at a ball); "sin_cos" gives two results, computed together
FUNCTIONS = {
    "sin_cos": lambda ball: ball.sin_cos(),
    "exp": lambda ball: (ball.exp(),),
    "log": lambda ball: (ball.log(),),
}
_STORES = {name: {} for name in FUNCTIONS}


def clear_store() -> None:
    """Forget the enclosures kept per process (they are proved either way: this only costs their recomputation)."""
    for store in _STORES.values():
        store.clear()


def directed_floats(ball) -> tuple[float, float]:
    """The largest float ≤ the ball and the smallest float ≥ it."""
    lower, upper = float(ball.lower()), float(ball.upper())
    if ball.is_nan():
        return -_INF, _INF
    if not (np.isfinite(lower) and np.isfinite(upper)):
        return float(np.nextafter(lower, -_INF)), float(np.nextafter(upper, _INF))
    if flint.arb(lower) > ball.lower():
        lower = float(np.nextafter(lower, -_INF))
    if flint.arb(upper) < ball.upper():
        upper = float(np.nextafter(upper, _INF))
    return lower, upper


def outward_floats(balls: list) -> tuple[np.ndarray, np.ndarray]:
    """Float arrays (lower, upper) with lower ≤ every member of each ball ≤ upper, a few ulps apart."""
    mid = np.array([float(b) for b in balls], dtype=float)
    rad = np.array([float(b.rad()) for b in balls], dtype=float)
    # mid and rad are faithful roundings of the ball's exact midpoint and radius: a step outwards bounds each
    with np.errstate(invalid="ignore", over="ignore"):
        rad_up = np.nextafter(rad, _INF)
        lower = np.nextafter(np.nextafter(mid, -_INF) - rad_up, -_INF)
        upper = np.nextafter(np.nextafter(mid, _INF) + rad_up, _INF)
    # beyond the largest double (exp near overflow) mid ± rad says nothing, and arb may know nothing (NaN):
    # the ball's own ends still bound it
    for i in np.flatnonzero(~(np.isfinite(mid) & np.isfinite(rad))):
        lower[i], upper[i] = directed_floats(balls[i])
    return lower, upper


def values_and_errors(function: str, points: list) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per result of ``function``, floats (value, error) with |value − exact| ≤ error at each of ``points``
    (exact arb numbers, or floats)."""
    balls = _balls(function, points)
    columns = []
    for k in range(len(balls[0]) if balls else 0):
        values, errors = [], []
        for ball in (b[k] for b in balls):
            value = float(ball)
            bound = (ball - value).abs_upper()  # exact: ≥ |value − x| for every x in the ball
            error = float(bound)
            if flint.arb(error) < bound:
                error = float(np.nextafter(error, _INF))
            values.append(value)
            errors.append(error if ball.is_finite() else np.nan)
        columns.append((np.array(values), np.array(errors)))
    return columns


def point_enclosures(function: str, points) -> np.ndarray:
    """(2·results, *shape): lower and upper of each of ``function``'s results at every finite float point."""
    points = np.asarray(points, dtype=float)
    count = len(FUNCTIONS[function](flint.arb(0)))
    if not np.isfinite(points).all():
        raise ValueError("arb enclosures are taken at finite points only")
    if points.size == 0:
        return np.empty((2 * count,) + points.shape)
    store = _STORES[function]
    distinct, where = np.unique(points.ravel(), return_inverse=True)
    values = distinct.tolist()
    rows = [store.get(v) for v in values]
    missing = [i for i, row in enumerate(rows) if row is None]
    if missing:
        balls = _balls(function, [values[i] for i in missing])
        columns = []
        for k in range(count):
            lower, upper = outward_floats([b[k] for b in balls])
            columns += [lower.tolist(), upper.tolist()]
        if len(store) + len(missing) > STORE_LIMIT:
            store.clear()
        for i, row in zip(missing, zip(*columns)):
            rows[i] = store[values[i]] = row
    table = np.array(rows, dtype=float).T  # (2·count, distinct)
    return table[:, where].reshape((2 * count,) + points.shape)


def _balls(function: str, points: list) -> list:
    evaluate = FUNCTIONS[function]
    old = flint.ctx.prec
    flint.ctx.prec = WORKING_BITS
    try:
        return [evaluate(p if isinstance(p, flint.arb) else flint.arb(p)) for p in points]
    finally:
        flint.ctx.prec = old
