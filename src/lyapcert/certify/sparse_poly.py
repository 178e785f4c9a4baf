"""Sparse polynomials in a few real variables and one angle, with coefficients affine in decision variables.

A term is the monomial Π x_i^e_i times cos(fθ/2) or sin(fθ/2), the frequency f counted in half turns so that the
half-angle functions of a Gram basis are terms too. Its key is one integer: the exponents packed four bits each
(so multiplying monomials adds keys), then the angle function. Its coefficient is a map {decision variable:
number}, the variable None for the constant part. Numbers may be floats (to build an SDP) or arb balls
(python-flint, to check a certificate rigorously): the algebra only adds and multiplies them, and a product of two
polynomials needs one side constant in the decision variables. Products of angle functions are expanded by the
product-to-sum formulas, whose weights are ±1/2: exact.
"""

from __future__ import annotations

from functools import lru_cache

__all__ = ["Poly", "key_exponents", "key_angle", "MAX_EXPONENT"]

#: exponents are packed in four bits: a product whose degree in one variable passes this is refused
MAX_EXPONENT = 15
_ANGLE_BITS = 8  # kind (1 bit: sine) and half-frequency (7 bits)


def _angle_code(kind: str, frequency: int) -> int:
    return (frequency << 1) | (1 if kind == "s" else 0)


def key_angle(key: int) -> tuple[str, int]:
    """("c" or "s", half-frequency) of a key."""
    code = key & ((1 << _ANGLE_BITS) - 1)
    return ("s" if code & 1 else "c"), code >> 1


def key_exponents(key: int, nvars: int) -> tuple:
    mono = key >> _ANGLE_BITS
    return tuple((mono >> (4 * i)) & 15 for i in range(nvars))


@lru_cache(maxsize=None)
def _angle_product(c1: int, c2: int) -> tuple:
    """cos/sin(f1·θ/2)·cos/sin(f2·θ/2) as (angle code, weight) terms with frequencies ≥ 0."""
    s1, f1, s2, f2 = c1 & 1, c1 >> 1, c2 & 1, c2 >> 1
    if not s1 and not s2:
        raw = (("c", f1 - f2, 0.5), ("c", f1 + f2, 0.5))
    elif s1 and s2:
        raw = (("c", f1 - f2, 0.5), ("c", f1 + f2, -0.5))
    elif s1:
        raw = (("s", f1 + f2, 0.5), ("s", f1 - f2, 0.5))
    else:
        raw = (("s", f1 + f2, 0.5), ("s", f2 - f1, 0.5))
    out = {}
    for kind, frequency, weight in raw:
        if frequency < 0:
            frequency, weight = -frequency, (weight if kind == "c" else -weight)
        if kind == "s" and frequency == 0:
            continue
        code = _angle_code(kind, frequency)
        out[code] = out.get(code, 0.0) + weight
    return tuple((code, weight) for code, weight in out.items() if weight != 0)


_MASK = (1 << _ANGLE_BITS) - 1


class Poly:
    """Σ_key coefficient(key)·term(key); see the module docstring."""

    __slots__ = ("terms", "nvars")

    def __init__(self, nvars: int, terms: dict | None = None):
        self.nvars = nvars
        self.terms = terms if terms is not None else {}

    # construction
    @classmethod
    def constant(cls, nvars: int, value) -> "Poly":
        return cls(nvars, {0: {None: value}})

    @classmethod
    def variable(cls, nvars: int, index: int, scale=1.0) -> "Poly":
        return cls(nvars, {(1 << (4 * index)) << _ANGLE_BITS: {None: scale}})

    @classmethod
    def angle(cls, nvars: int, kind: str, half_frequency: int, scale=1.0) -> "Poly":
        if kind == "s" and half_frequency == 0:
            return cls(nvars)
        return cls(nvars, {_angle_code(kind, half_frequency): {None: scale}})

    @classmethod
    def decision(cls, nvars: int, index: int, scale=1.0) -> "Poly":
        return cls(nvars, {0: {index: scale}})

    def copy(self) -> "Poly":
        return Poly(self.nvars, {k: dict(v) for k, v in self.terms.items()})

    def tagged(self, variable: int, scale=1.0) -> "Poly":
        """This polynomial (constant in the decisions) times the decision variable ``variable``."""
        return Poly(self.nvars, {k: {variable: cs[None] * scale} for k, cs in self.terms.items()})

    # arithmetic
    def add(self, other: "Poly", scale=1.0) -> "Poly":
        """self += scale·other, in place; returns self."""
        for key, coefficients in other.terms.items():
            mine = self.terms.get(key)
            if mine is None:
                self.terms[key] = {v: c * scale for v, c in coefficients.items()}
            else:
                for v, c in coefficients.items():
                    mine[v] = mine[v] + c * scale if v in mine else c * scale
        return self

    def __add__(self, other: "Poly") -> "Poly":
        return self.copy().add(other)

    def __sub__(self, other: "Poly") -> "Poly":
        return self.copy().add(other, -1.0)

    def scaled(self, factor) -> "Poly":
        return Poly(self.nvars, {k: {v: c * factor for v, c in cs.items()} for k, cs in self.terms.items()})

    def is_constant_in_decisions(self) -> bool:
        return all(len(cs) == 1 and None in cs for cs in self.terms.values())

    def __mul__(self, other: "Poly") -> "Poly":
        left_constant, right_constant = self.is_constant_in_decisions(), other.is_constant_in_decisions()
        if not (left_constant or right_constant):
            raise ValueError("a product of two polynomials that both hold decision variables is not affine")
        if left_constant and right_constant:
            return self._constant_product(other)
        if not left_constant:
            return other * self
        out: dict = {}
        for k1, c1 in self.terms.items():
            x1 = c1[None]
            m1, a1 = k1 >> _ANGLE_BITS, k1 & _MASK
            for k2, c2 in other.terms.items():
                mono = (m1 + (k2 >> _ANGLE_BITS)) << _ANGLE_BITS
                for code, weight in _angle_product(a1, k2 & _MASK):
                    target = out.setdefault(mono | code, {})
                    for v, x2 in c2.items():
                        value = x1 * x2 * weight
                        target[v] = target[v] + value if v in target else value
        return Poly(self.nvars, out)

    def _constant_product(self, other: "Poly") -> "Poly":
        out: dict = {}
        for k1, c1 in self.terms.items():
            x1 = c1[None]
            m1, a1 = k1 >> _ANGLE_BITS, k1 & _MASK
            for k2, c2 in other.terms.items():
                mono = (m1 + (k2 >> _ANGLE_BITS)) << _ANGLE_BITS
                x = x1 * c2[None]
                for code, weight in _angle_product(a1, k2 & _MASK):
                    key = mono | code
                    previous = out.get(key)
                    out[key] = x * weight if previous is None else previous + x * weight
        return Poly(self.nvars, {k: {None: v} for k, v in out.items()})

    def substitute(self, values: dict, zero) -> dict:
        """The constant polynomial with every decision variable replaced by its value: {key: number}."""
        out = {}
        for key, coefficients in self.terms.items():
            total = zero
            for v, c in coefficients.items():
                total = total + (c if v is None else c * values[v])
            out[key] = total
        return out
