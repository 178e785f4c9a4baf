"""Verdicts and the evidence-carrying result of one obligation check.

A verdict is one of four values (see :class:`Verdict`); the result object
carries everything needed to judge it later: margin, method, solver status,
witness, exact certificates and timing. Results serialise to plain JSON.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

__all__ = ["Verdict", "Result", "jsonable", "weakest"]


class Verdict(str, enum.Enum):
    """Outcome of a check, ordered by strength of the positive claim."""

    PROVED = "proved"  # exact, or rigorous bounds covering the whole region
    HOLDS_NUMERICALLY = "holds-numerically"  # floating point says yes, no exact re-check
    INCONCLUSIVE = "inconclusive"  # budget, solver status, region too large ...
    REFUTED = "refuted"  # a concrete witness, re-evaluated independently

    @property
    def strength(self) -> int:
        return {"proved": 3, "holds-numerically": 2, "inconclusive": 1, "refuted": 0}[self.value]

    def at_least(self, required: "Verdict") -> bool:
        """True when this verdict meets ``required`` (refuted meets nothing)."""
        if self is Verdict.REFUTED:
            return False
        return self.strength >= required.strength


def weakest(verdicts) -> Verdict:
    """The verdict of a conjunction: refuted beats inconclusive beats ... proved."""
    verdicts = list(verdicts)
    if not verdicts:
        return Verdict.PROVED
    return min(verdicts, key=lambda v: v.strength)


def jsonable(value: Any) -> Any:
    """Convert numbers (Fraction, numpy, sympy) and containers into JSON values.

    A Fraction becomes {"float": f, "exact": "p/q"} so exact data survives.
    """
    import numpy as np

    try:
        import sympy
    except ImportError:  # pragma: no cover - sympy is a core dependency
        sympy = None
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, Fraction):
        return {"float": float(value), "exact": f"{value.numerator}/{value.denominator}"}
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return [jsonable(v) for v in value.tolist()]
    if sympy is not None and isinstance(value, sympy.Basic):
        if value.is_Rational:
            return jsonable(Fraction(int(value.p), int(value.q)))
        if value.is_number:
            return float(value)
        return str(value)
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "to_dict"):
        return jsonable(value.to_dict())
    return str(value)


@dataclass
class Result:
    """Evidence for one obligation.

    ``margin`` is signed: positive means the inequality holds by that much
    (in the units of ``margin_units``), negative means it is violated.
    ``witness`` is a dict describing a counterexample (state, configuration,
    eigenvector, equilibrium) that was re-evaluated independently, or None.
    ``certificates`` are exact, solver-free artefacts that ``recheck`` verifies.
    """

    verdict: Verdict
    method: str
    message: str = ""
    margin: Any = None
    margin_units: str = ""
    value: Any = None
    witness: dict | None = None
    solver: dict | None = None
    certificates: list = field(default_factory=list)
    details: dict = field(default_factory=dict)
    refutes_conclusion: bool = False
    caused_by: tuple = ()  # refuted premises this refutation follows from (the step itself is valid)
    seconds: float = 0.0
    lmi_solves: list = field(default_factory=list)  # every LMI solve of the check, for recheck's offline replay

    def to_dict(self) -> dict:
        return {
            "verdict": self.verdict.value,
            "method": self.method,
            "message": self.message,
            "margin": jsonable(self.margin),
            "margin_units": self.margin_units,
            "value": jsonable(self.value),
            "witness": jsonable(self.witness),
            "solver": jsonable(self.solver),
            "certificates": jsonable(self.certificates),
            "details": jsonable(self.details),
            "refutes_conclusion": self.refutes_conclusion,
            "caused_by": list(self.caused_by),
            "seconds": round(self.seconds, 6),
            "lmi_solves": jsonable(self.lmi_solves),
        }
