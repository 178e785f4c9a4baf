"""Vectorised interval arithmetic with outward rounding, and a compiler from
sympy expressions to interval (and float) evaluators.

Soundness model. IEEE-754 +, -, *, / and sqrt are correctly rounded (error at
most half an ulp), so widening each result by one ulp (``nextafter``) encloses
the exact result. sin, cos, exp and log assume nothing of a math library: at
the interval ends that decide the enclosure they are ``certify.elementary``'s,
arguments reduced exactly to a grid whose values are arb balls of
python-flint (radii proved by FLINT), the rest Taylor polynomials with every
rounding bounded. Which ends decide (whether a sin or cos interval holds an
extremum) is found in floats with a margin that can only widen the enclosure;
an interval with an end beyond 1e6 in magnitude falls back to [-1, 1], a
point of any size is enclosed to a few ulps. Constants (pi, sqrt(2),
cos(1/3), ...) are arb balls too, rounded to the neighbouring floats.
"""

from __future__ import annotations

import functools

from fractions import Fraction

import numpy as np
import sympy
from lyapcert.certify.arb_constants import arb_of
from lyapcert.certify.arb_elementary import directed_floats
from lyapcert.certify.elementary import exp_enclosure, log_enclosure, sin_cos_enclosure
from lyapcert.core.expression_reader import as_sympy

__all__ = ["Interval", "compile_interval", "compile_float", "interval_constant"]

_INF = np.inf
_LARGEST = np.finfo(float).max


def _down(x):
    return np.nextafter(x, -_INF)


def _up(x):
    return np.nextafter(x, _INF)


class Interval:
    """Arrays of closed intervals [lo, hi] (broadcasting like numpy)."""

    __slots__ = ("lo", "hi")
    __array_priority__ = 1000

    def __init__(self, lo, hi=None):
        lo = np.asarray(lo, dtype=float)
        hi = lo if hi is None else np.asarray(hi, dtype=float)
        self.lo, self.hi = lo, hi

    # ----------------------------------------------------------------- helpers
    @staticmethod
    def _coerce(other) -> "Interval":
        if isinstance(other, Interval):
            return other
        return interval_constant(other)

    @property
    def mid(self):
        return 0.5 * (self.lo + self.hi)

    @property
    def width(self):
        return self.hi - self.lo

    def contains(self, x) -> np.ndarray:
        return (self.lo <= x) & (x <= self.hi)

    def __repr__(self):
        return f"Interval(lo={self.lo!r}, hi={self.hi!r})"

    # -------------------------------------------------------------- arithmetic
    def __neg__(self):
        return Interval(-self.hi, -self.lo)

    def __add__(self, other):
        o = self._coerce(other)
        return Interval(_down(self.lo + o.lo), _up(self.hi + o.hi))

    __radd__ = __add__

    def __sub__(self, other):
        o = self._coerce(other)
        return Interval(_down(self.lo - o.hi), _up(self.hi - o.lo))

    def __rsub__(self, other):
        return self._coerce(other) - self

    def __mul__(self, other):
        o = self._coerce(other)
        with np.errstate(invalid="ignore", over="ignore"):
            p1, p2, p3, p4 = self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi
            lo = np.fmin(np.fmin(p1, p2), np.fmin(p3, p4))
            hi = np.fmax(np.fmax(p1, p2), np.fmax(p3, p4))
            # 0 * inf is nan (and then so is the sum): the true product set is unbounded there.
            # The sum is also nan when +inf and -inf both occur, where [-inf, inf] is right too.
            bad = np.isnan(p1 + p2 + p3 + p4)
        if bad.any():
            lo = np.where(bad, -_INF, lo)
            hi = np.where(bad, _INF, hi)
        return Interval(_down(lo), _up(hi))

    __rmul__ = __mul__

    def reciprocal(self):
        straddles = (self.lo <= 0) & (self.hi >= 0)
        with np.errstate(divide="ignore", over="ignore"):
            lo = np.where(straddles, -_INF, _down(1.0 / self.hi))
            hi = np.where(straddles, _INF, _up(1.0 / self.lo))
        return Interval(lo, hi)

    def __truediv__(self, other):
        return self * self._coerce(other).reciprocal()

    def __rtruediv__(self, other):
        return self._coerce(other) * self.reciprocal()

    def __pow__(self, n):
        if isinstance(n, (int, np.integer)):
            return self.pow_int(int(n))
        raise TypeError("Interval ** supports integer exponents; use sqrt() for 1/2")

    def pow_int(self, n: int):
        if n == 0:
            return Interval(np.ones_like(self.lo))
        if n < 0:
            return self.pow_int(-n).reciprocal()
        if n == 1:
            return self
        with np.errstate(over="ignore"):
            a, b = self.lo**n, self.hi**n
        if n % 2:
            return Interval(_down(a), _up(b))
        lo = np.where((self.lo <= 0) & (self.hi >= 0), 0.0, np.minimum(a, b))
        # x**n is computed by repeated multiplication: allow n ulps each way.
        with np.errstate(over="ignore"):
            lo = np.maximum(lo * (1 - 2 * n * np.finfo(float).eps), 0.0)
            hi = np.maximum(a, b) * (1 + 2 * n * np.finfo(float).eps)
        return Interval(_down(lo), _up(hi))

    def sqr(self):
        return self.pow_int(2)

    def sqrt(self):
        # For quantities that are mathematically >= 0, a negative lower end is overestimation of the
        # argument's enclosure and is clamped. An argument certainly negative on a cell (hi < 0) has no real
        # square root there: the enclosure is NaN, so no bound built on it can hold (callers that may meet
        # such arguments check the domain first, as claims.check_bound does).
        lo = np.sqrt(np.maximum(self.lo, 0.0))
        hi = np.sqrt(np.maximum(self.hi, 0.0))
        undefined = np.asarray(self.hi) < 0
        lo, hi = np.maximum(_down(lo), 0.0), _up(hi)
        if np.any(undefined):
            lo, hi = np.where(undefined, np.nan, lo), np.where(undefined, np.nan, hi)
        return Interval(lo, hi)

    def abs(self):
        lo = np.where((self.lo <= 0) & (self.hi >= 0), 0.0, np.minimum(np.abs(self.lo), np.abs(self.hi)))
        hi = np.maximum(np.abs(self.lo), np.abs(self.hi))
        return Interval(lo, hi)

    def sign(self):
        lo = np.where(self.lo > 0, 1.0, np.where(self.lo == 0, 0.0, -1.0))
        hi = np.where(self.hi < 0, -1.0, np.where(self.hi == 0, 0.0, 1.0))
        return Interval(lo, hi)

    def exp(self):
        # exp is increasing: its enclosure at the lower end bounds from below, at the upper end from above
        lower, upper = _increasing(self.lo, self.hi, exp_enclosure, at_plus_inf=(_LARGEST, _INF),
                                   at_minus_inf=(0.0, 0.0))
        return Interval(lower, upper)

    def log(self):
        # ln is increasing on (0, inf). A lower end <= 0 leaves the enclosure unbounded below; an upper end <= 0
        # (no logarithm on the cell at all) is taken at 1e-320 as it always was.
        lo, hi = np.broadcast_arrays(self.lo, self.hi)
        positive = lo > 0
        lower, upper = _increasing(np.where(positive, lo, 1.0), np.where(hi > 0, hi, 1e-320), log_enclosure,
                                   at_plus_inf=(_LARGEST, _INF), at_minus_inf=(np.nan, np.nan))
        return Interval(np.where(positive, lower, -_INF), upper)

    def sin(self):
        return self._periodic(0, np.pi / 2)

    def cos(self):
        return self._periodic(2, 0.0)

    def _periodic(self, row, peak):
        """Enclosure of sin (``row`` 0 of sin_cos_enclosure) or cos (row 2): its ends plus extrema inside.

        ``peak`` is the location of a maximum (sin: pi/2, cos: 0); minima are at
        peak + pi. Extremum detection uses a slightly enlarged interval, which
        can only add an extremum (a wider, still valid enclosure). The ends are
        enclosed only where they decide a bound; a point (lo == hi) is enclosed
        by its ends, whatever its size.
        """
        lo, hi = (self.lo, self.hi) if self.lo.shape == self.hi.shape else np.broadcast_arrays(self.lo, self.hi)
        if lo is hi or (lo == hi).all():  # points (centres of cells, say): their ends are all there is
            ends = sin_cos_enclosure(lo)
            return Interval(ends[row].copy(), ends[row + 1].copy())
        two_pi, trough = 2 * np.pi, peak + np.pi
        with np.errstate(invalid="ignore", over="ignore"):
            magnitude = np.maximum(np.abs(lo), np.abs(hi))
            point = lo == hi
            # a point needs no margin: flagged or not, its enclosure is sound
            slack = 2e-9 * (1 + magnitude) * ~point
            a, b = lo - slack, hi + slack
            has_max = peak + np.ceil((a - peak) / two_pi) * two_pi <= b
            has_min = trough + np.ceil((a - trough) / two_pi) * two_pi <= b
            # a NaN or infinite end fails the first test; a long way out, only a point is enclosed by its ends
            wide = ~((hi - lo) < two_pi) | ((magnitude > 1e6) & ~point)
        needs_ends = ~(wide | (has_max & has_min))
        if not needs_ends.any():
            return Interval(np.full(lo.shape, -1.0), np.full(lo.shape, 1.0))
        every = needs_ends.all()
        ends = sin_cos_enclosure(np.stack([lo, hi]) if every else np.stack([lo[needs_ends], hi[needs_ends]]))
        upper = np.where(has_max if every else has_max[needs_ends], 1.0, np.maximum(ends[row + 1, 0], ends[row + 1, 1]))
        lower = np.where(has_min if every else has_min[needs_ends], -1.0, np.minimum(ends[row, 0], ends[row, 1]))
        if every:
            return Interval(lower, upper)
        out_lo, out_hi = np.full(lo.shape, -1.0), np.full(lo.shape, 1.0)
        out_lo[needs_ends], out_hi[needs_ends] = lower, upper
        return Interval(out_lo, out_hi)

    def intersect(self, other):
        """Intersection of two enclosures of the same quantity (both valid)."""
        o = self._coerce(other)
        return Interval(np.maximum(self.lo, o.lo), np.minimum(self.hi, o.hi))


def _increasing(lo, hi, enclosure, *, at_plus_inf, at_minus_inf):
    """For an increasing function: (a lower bound at each lower end, an upper bound at each upper end), from
    ``enclosure`` at finite ends and the given (lower, upper) pairs at infinite ones; NaN stays NaN."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    ends = np.stack([lo, hi] if lo.shape == hi.shape else np.broadcast_arrays(lo, hi))
    finite = np.isfinite(ends)
    if finite.all():
        bounds = enclosure(ends)
        return bounds[0, 0], bounds[1, 1]
    lower, upper = np.full(ends.shape, np.nan), np.full(ends.shape, np.nan)
    if finite.any():
        lower[finite], upper[finite] = enclosure(ends[finite])
    for value, (low, high) in ((_INF, at_plus_inf), (-_INF, at_minus_inf)):
        lower[ends == value], upper[ends == value] = low, high
    return lower[0], upper[1]


def interval_constant(value) -> Interval:
    """A tight enclosure of an exact constant (int, Fraction, sympy number)."""
    if isinstance(value, Interval):
        return value
    if isinstance(value, (int, np.integer)) and abs(int(value)) < 2**53:
        return Interval(float(value))
    if isinstance(value, (float, np.floating)):
        return Interval(float(value))
    if isinstance(value, np.ndarray):
        return Interval(value)
    if isinstance(value, Fraction):
        try:
            f = float(value)
        except OverflowError:  # beyond the doubles: between the largest one and infinity
            largest = np.finfo(float).max
            return Interval(largest, np.inf) if value > 0 else Interval(-np.inf, -largest)
        if Fraction(f) == value:
            return Interval(f)
        return Interval(_down(f), _up(f))
    value = as_sympy(value)
    if value.is_Rational:
        return interval_constant(Fraction(int(value.p), int(value.q)))
    if value.is_Float:
        return Interval(float(value))
    if value.is_number and value.is_real:
        try:  # pi, E, sqrt(2), cos(1/3) ...: an arb ball, its radius proved
            lower, upper = directed_floats(arb_of(value))
        except ValueError:
            lower = upper = np.nan
        if np.isfinite(lower) and np.isfinite(upper):
            return Interval(lower, upper)
        # a constant arb_of does not take: 30 digits from sympy's evalf, then widened
        approx = sympy.N(value, 30)
        f = float(approx)
        err = abs(sympy.Rational(approx) - sympy.Rational(f)) + sympy.Rational(1, 10**25) * max(1, abs(f))
        return Interval(_down(f - float(err)), _up(f + float(err)))
    raise TypeError(f"cannot enclose {value!r}: not a real constant")


_FUNCTIONS = {
    sympy.sin: Interval.sin,
    sympy.cos: Interval.cos,
    sympy.exp: Interval.exp,
    sympy.log: Interval.log,
    sympy.Abs: Interval.abs,
    sympy.sign: Interval.sign,
}


def _interval_node(expr, args):
    if expr.is_Add:
        total = args[0]
        for a in args[1:]:
            total = total + a
        return total
    if expr.is_Mul:
        total = args[0]
        for a in args[1:]:
            total = total * a
        return total
    if expr.is_Pow:
        base, exponent = args[0], expr.exp
        if exponent.is_Integer:
            return base.pow_int(int(exponent))
        if exponent.is_Rational and exponent.q == 2:
            root = base.sqrt()
            return root.pow_int(int(exponent.p))
        raise TypeError(f"unsupported power {expr}")
    for fn, method in _FUNCTIONS.items():
        if expr.func is fn:
            return method(args[0])
    raise TypeError(f"interval evaluation does not support {expr.func.__name__} in {expr}")


def compile_interval(exprs, symbols):
    """Compile sympy expressions into ``f(*intervals) -> list[Interval]``.

    Common subexpressions are evaluated once (sympy.cse); each input is an
    Interval of arrays, so one call evaluates thousands of cells. The compiled
    program is kept per process for each (expressions, symbols): a region
    search asks about the same expression many times, and the program is a
    pure function of it.
    """
    single = not isinstance(exprs, (list, tuple))
    exprs = tuple(as_sympy(e) for e in ([exprs] if single else exprs))
    return _memoised(_compiled_interval, exprs, tuple(symbols), single)


def _memoised(compiler, exprs, symbols: tuple, single: bool):
    try:
        hash((exprs, symbols))
    except TypeError:  # a mutable sympy matrix among them: compile it afresh
        return compiler.__wrapped__(exprs, symbols, single)
    return compiler(exprs, symbols, single)


@functools.lru_cache(maxsize=256)
def _compiled_interval(exprs: tuple, symbols: tuple, single: bool):
    replacements, reduced = sympy.cse(list(exprs), optimizations="basic")
    symbols = list(symbols)
    program, constants, outputs = _flatten(replacements, reduced, symbols)

    def evaluate(*inputs):
        slots = list(inputs) + constants + [None] * len(program)
        base = len(inputs) + len(constants)
        for i, (node, args) in enumerate(program):
            slots[base + i] = _interval_node(node, [slots[a] for a in args])
        out = [slots[k] for k in outputs]
        if inputs:
            shape = np.broadcast(*[np.asarray(i.lo) for i in inputs]).shape
            out = [Interval(np.broadcast_to(o.lo, shape), np.broadcast_to(o.hi, shape)) for o in out]
        return out[0] if single else out

    return evaluate


def _flatten(replacements, reduced, symbols):
    """A straight-line program: slots are the inputs, then the constants (enclosed once, at compile
    time), then one slot per operation in evaluation order; no sympy work is left for evaluation."""
    index = {s: i for i, s in enumerate(symbols)}
    constants, program = [], []
    pending = {}

    def visit(node):
        if node in index:
            return index[node]
        if node in pending:
            return pending[node]
        if node.is_number:
            constants.append((node, interval_constant(node)))
            slot = ("c", len(constants) - 1)
        elif node.is_Symbol:
            raise KeyError(f"no value for symbol {node}")
        else:
            args = [visit(a) for a in node.args]
            program.append((node, args))
            slot = ("p", len(program) - 1)
        pending[node] = slot
        return slot

    for sym, sub in replacements:  # cse symbols name the slot of their subexpression
        pending[sym] = visit(sub)
    outputs = [visit(e) for e in reduced]
    n_in, n_c = len(symbols), len(constants)

    def resolve(slot):
        if isinstance(slot, int):
            return slot
        kind, k = slot
        return n_in + k if kind == "c" else n_in + n_c + k

    program = [(node, [resolve(a) for a in args]) for node, args in program]
    return program, [c for _, c in constants], [resolve(o) for o in outputs]


def compile_float(exprs, symbols):
    """Plain numpy evaluator (for sampling and local optimisation), kept per process like compile_interval's."""
    single = not isinstance(exprs, (list, tuple))
    return _memoised(_compiled_float, as_sympy(exprs) if single else tuple(as_sympy(e) for e in exprs),
                     tuple(symbols), single)


@functools.lru_cache(maxsize=256)
def _compiled_float(exprs, symbols: tuple, single: bool):
    exprs = _float_ready(exprs) if single else [_float_ready(e) for e in exprs]
    return sympy.lambdify(list(symbols), exprs, modules="numpy", cse=True)


def _float_ready(expr):
    """``expr`` with each exact number too long to print as code (a high power of a witness's exact coordinates)
    replaced by its 17-digit float: this evaluator is a float one, where such a number is that float anyway."""
    long = {r: sympy.Float(r, 17) for r in expr.atoms(sympy.Rational)
            if max(abs(r.p).bit_length(), abs(r.q).bit_length()) > 3000}
    return expr.xreplace(long) if long else expr
