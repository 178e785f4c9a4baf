"""Closed intervals with exact rational endpoints, for scalar conditions whose
inputs are certified brackets (model constants) rather than exact numbers.

Only the operations the papers' scalar conditions need: + − × ÷ by a positive
interval, square root (endpoints rounded outward to a stated number of digits),
min/max. Every result encloses every value the exact formula can take.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from lyapcert.exact.rational import to_fraction

__all__ = ["RationalInterval"]


@dataclass(frozen=True)
class RationalInterval:
    lo: Fraction
    hi: Fraction

    @staticmethod
    def of(value, upper=None) -> "RationalInterval":
        if isinstance(value, RationalInterval):
            return value
        lo = to_fraction(value)
        hi = lo if upper is None else to_fraction(upper)
        if lo > hi:
            raise ValueError(f"empty interval [{lo}, {hi}]")
        return RationalInterval(lo, hi)

    def __add__(self, other):
        other = RationalInterval.of(other)
        return RationalInterval(self.lo + other.lo, self.hi + other.hi)

    __radd__ = __add__

    def __neg__(self):
        return RationalInterval(-self.hi, -self.lo)

    def __sub__(self, other):
        return self + (-RationalInterval.of(other))

    def __rsub__(self, other):
        return RationalInterval.of(other) - self

    def __mul__(self, other):
        other = RationalInterval.of(other)
        products = [a * b for a in (self.lo, self.hi) for b in (other.lo, other.hi)]
        return RationalInterval(min(products), max(products))

    __rmul__ = __mul__

    def __truediv__(self, other):
        other = RationalInterval.of(other)
        if other.lo <= 0 <= other.hi:
            raise ZeroDivisionError(f"division by an interval containing 0: [{other.lo}, {other.hi}]")
        return self * RationalInterval(1 / other.hi, 1 / other.lo)

    def __rtruediv__(self, other):
        return RationalInterval.of(other) / self

    def __pow__(self, k: int):
        if k != 2:
            raise ValueError("only squares are supported")
        ends = sorted([self.lo * self.lo, self.hi * self.hi])
        low = Fraction(0) if self.lo <= 0 <= self.hi else ends[0]
        return RationalInterval(low, ends[1])

    def sqrt(self, digits: int = 30) -> "RationalInterval":
        if self.lo < 0:
            raise ValueError(f"square root of an interval reaching below 0: [{self.lo}, {self.hi}]")
        scale = 10**digits

        def floor_sqrt(x: Fraction) -> Fraction:
            return Fraction(math.isqrt(x.numerator * scale * scale // x.denominator), scale)

        lo = floor_sqrt(self.lo)
        hi = floor_sqrt(self.hi)
        if hi * hi < self.hi:
            hi += Fraction(1, scale)
        return RationalInterval(lo, hi)

    def max(self, other):
        other = RationalInterval.of(other)
        return RationalInterval(max(self.lo, other.lo), max(self.hi, other.hi))

    def min(self, other):
        other = RationalInterval.of(other)
        return RationalInterval(min(self.lo, other.lo), min(self.hi, other.hi))

    def sign(self) -> int | None:
        """+1 if certainly > 0, −1 if certainly < 0 (≤ 0 counts as −1 when hi ≤ 0), None if undecided."""
        if self.lo > 0:
            return 1
        if self.hi <= 0:
            return -1
        return None

    @property
    def mid(self) -> float:
        return float((self.lo + self.hi) / 2)

    def to_dict(self):
        return {"lower": self.lo, "upper": self.hi, "approx": self.mid}

    def __repr__(self):
        return f"[{float(self.lo):.10g}, {float(self.hi):.10g}]"
