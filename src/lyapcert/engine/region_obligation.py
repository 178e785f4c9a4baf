"""``lyapcert roa --proof ID --gains FILE`` for a proof whose region of attraction is one of its own obligations.

The obligation and its simulation obligation (and what they depend on) run as ``verify --only`` would run them;
their details give the report's bracket, witness, inner ball and runs, so the report and the verdicts are one
computation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from lyapcert.core.obligation import ObligationRegion, Proof
from lyapcert.core.results import Verdict
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.engine.runner import build_context, run_obligations

__all__ = ["ObligationBracket", "obligation_region"]


@dataclass
class ObligationBracket:
    proof: str
    gain_set: str
    obligation: str
    verdict: str
    status: str  # "bracketed" (a level certified) or "inconclusive"
    reason: str
    level_lower: float | None = None
    level_upper: float | None = None
    relative_width: float | None = None
    witness: dict | None = None
    inner_ball_radius: float | None = None
    monte_carlo: dict | None = None
    details: dict = field(default_factory=dict)
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"mode": "obligation", "proof": self.proof, "gain_set": self.gain_set, "obligation": self.obligation,
                "verdict": self.verdict, "status": self.status, "reason": self.reason, "level_lower": self.level_lower,
                "level_upper": self.level_upper, "relative_width": self.relative_width, "witness": self.witness,
                "inner_ball_radius": self.inner_ball_radius, "monte_carlo": self.monte_carlo,
                "details": self.details, "seconds": self.seconds}


def obligation_region(proof: Proof, gains, *, tolerances: Tolerances = DEFAULT_TOLERANCES,
                      progress=None) -> ObligationBracket:
    spec = proof.region
    assert isinstance(spec, ObligationRegion)
    started = time.perf_counter()
    ctx = build_context(proof, gains, tolerances=tolerances, progress=progress)
    run_obligations(ctx, {spec.obligation} | ({spec.runs} if spec.runs else set()))
    result = ctx.results[spec.obligation]
    details = dict(result.details or {})
    runs = (ctx.results[spec.runs].details or {}).get("runs") if spec.runs else None
    proved = result.verdict is Verdict.PROVED
    return ObligationBracket(
        proof.id, gains.name, spec.obligation, result.verdict.value, "bracketed" if proved else "inconclusive",
        result.message, level_lower=details.get("level_lower") if proved else None,
        level_upper=details.get("level_upper"), relative_width=details.get("relative_width"),
        witness=details.get("witness"), inner_ball_radius=details.get("inner_ball_radius"),
        monte_carlo=runs, details=details, seconds=time.perf_counter() - started)
