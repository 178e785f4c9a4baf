"""Desired trajectories qd(t) as sympy expressions in t, their analytic
derivatives, and certified bounds on their norms over a time interval.

A trajectory enters the closed loop in two ways: as free symbols (qd, q̇d, q̈d)
for the structural identities, which must hold for every trajectory, and as
the expressions themselves for simulation and for constants such as
sup ‖q̇d(t)‖.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sympy

from lyapcert.core.errors import GainFileError, InputError, ModelError
from lyapcert.core.expression_reader import CLAIM_FUNCTIONS, read_expression
from lyapcert.core.gainfile import exact_number
from lyapcert.certify import region
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["DesiredTrajectory", "paper_two_link_trajectory", "sup_norm", "trajectory_from_gains"]


@dataclass(frozen=True)
class DesiredTrajectory:
    name: str
    time: sympy.Symbol
    qd: sympy.Matrix  # expressions in ``time``
    start: sympy.Expr = sympy.Integer(0)
    end: sympy.Expr = sympy.Integer(5)
    period: sympy.Expr | None = None  # the trajectory repeats with this period (for t → ∞ arguments)

    def derivative(self, order: int) -> sympy.Matrix:
        return self.qd.diff(self.time, order) if order else self.qd

    def numeric(self, order: int = 0):
        """t (array) -> array of shape (len(t), n)."""
        fn = sympy.lambdify(self.time, list(self.derivative(order)), modules="numpy")

        def evaluate(t):
            t = np.atleast_1d(np.asarray(t, dtype=float))
            return np.stack([np.broadcast_to(v, t.shape) for v in fn(t)], axis=1)

        return evaluate


def paper_two_link_trajectory(qd1_sign: int = 1) -> DesiredTrajectory:
    """Sec. 4 of paper 002: qd1 = ±2cos(4πt/3) + sin(2πt/3), qd2 = 1 − 2cos(4πt/3) − sin(2πt/3).

    ``qd1_sign`` = −1 reads a leading minus the OCR cannot show (spec §3.2, variant qd1_sign).
    """
    if qd1_sign not in (1, -1):
        raise InputError(f"qd1_sign: expected +1 or -1, found {qd1_sign}")
    t = sympy.Symbol("t", real=True)
    c, s = sympy.cos(4 * sympy.pi * t / 3), sympy.sin(2 * sympy.pi * t / 3)
    qd = sympy.Matrix([qd1_sign * 2 * c + s, 1 - 2 * c - s])
    return DesiredTrajectory(f"paper 002 Sec. 4 (qd1 sign {qd1_sign:+d})", t, qd, 0, 5, sympy.Integer(3))


def sup_norm(trajectory: DesiredTrajectory, order: int, *, over_period: bool = False,
             tolerances: Tolerances = DEFAULT_TOLERANCES) -> dict:
    """Certified enclosures of sup_t ‖qd^(order)(t)‖₂ and of each |component|.

    ``over_period``: over one period [0, T] (which covers every t ≥ 0) instead of [start, end].
    """
    t = trajectory.time
    lo, hi = (0, trajectory.period) if over_period else (trajectory.start, trajectory.end)
    if over_period and trajectory.period is None:
        raise ModelError(f"trajectory {trajectory.name} declares no period")
    box = region.Box.of({t: (lo, hi)})
    signal = trajectory.derivative(order)
    norm = region.enclose_max(sympy.sqrt(sum(v**2 for v in signal)), box, tolerances=tolerances)
    components = [region.enclose_max(sympy.Abs(v), box, tolerances=tolerances) for v in signal]
    return {
        "interval": [str(lo), str(hi)],
        "norm": norm.to_dict(),
        "components": [c.to_dict() for c in components],
        "certified": norm.status == "proved" and all(c.status == "proved" for c in components),
    }


def trajectory_from_gains(gains, n: int, default) -> DesiredTrajectory:
    """The ``[trajectory]`` of a gain set: ``qd`` (one expression in t per joint, through the safe reader) and its
    ``period``; ``default()`` when qd is not given (None: qd is required, as for an arm of the user's own)."""
    qd = gains["trajectory.qd"]
    if qd is None:
        if default is None:
            raise GainFileError(gains.path, "trajectory.qd", f"a list of {n} expressions in t for an arm of your own",
                                "nothing (the field is missing)")
        return default()
    if len(qd) != n:
        raise GainFileError(gains.path, "trajectory.qd", f"a list of {n} expressions in t (one per joint)",
                            f"a list of length {len(qd)}")
    period = gains["trajectory.period"]
    if period is None:
        raise GainFileError(gains.path, "trajectory.period", "the period of qd [s]", "nothing (the field is missing)")
    t = sympy.Symbol("t", real=True)
    entries = [read_expression(text, {"t": t}, field=f"{gains.path}: trajectory.qd[{i}]", functions=CLAIM_FUNCTIONS)
               if isinstance(text, str) else exact_number(text, f"trajectory.qd[{i}]", gains.path)
               for i, text in enumerate(qd)]
    return DesiredTrajectory(f"qd of {Path(gains.path).name}", t, sympy.Matrix(entries), 0, period, period)
