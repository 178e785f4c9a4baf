"""The region of attraction of a set-point proof, from its own results, by LaSalle's invariance principle.

A passivity design gives V̇ ≤ 0 and not V̇ < 0 (V̇^σ = −k‖y − σ‖² vanishes on y = σ), so no shell of a level set
has V̇ < 0, and the strict certificate of ``certify.roa`` finds no level at all. What the proof does provide:

1. V̇ ≤ 0 for every state, as an exact identity (the proof's rate obligation);
2. V proper (its sublevel sets bounded): checked here, per proof;
3. on an invariant subset of {V̇ = 0} the loop sits at a closed-loop equilibrium given by a root of the proof's
   root map: exact identities, per proof;
4. every such root, enclosed by a complete Krawczyk cover of a box that must hold them all (the proof's root
   obligation).

Then every sublevel set K_c = {V − V(x*) ≤ c} is compact and forward invariant, each of its points tends to the
equilibria inside it, and K_c lies in the region of attraction as soon as it holds no equilibrium but x*: for
every c < c* = min over the other equilibria e of V(e) − V(x*). Each such e is itself a witness that K_c, c ≥ V(e)
− V(x*), does not (it stays where it is). So c* is bracketed by V's interval enclosure over the root boxes, and
with no other equilibrium it is +∞: the theorem's global claim.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import sympy

from lyapcert.certify.interval import Interval, compile_interval
from lyapcert.core.errors import InputError
from lyapcert.core.obligation import Proof
from lyapcert.core.results import Verdict
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.engine.runner import build_context, run_obligations
from lyapcert.engine.simulate import final_states, horizon_from_linearisation
from lyapcert.exact.identities import check_zero

__all__ = ["LaSalleBracket", "lasalle_region"]


@dataclass
class LaSalleBracket:
    proof: str
    gain_set: str
    status: str  # "global", "bracketed", "no level" or "inconclusive"
    reason: str
    level_lower: float | None = None  # +inf for "global"
    level_upper: float | None = None
    witness: dict | None = None
    premises: dict = field(default_factory=dict)
    chain: dict = field(default_factory=dict)
    proper: str = ""
    equilibria: list = field(default_factory=list)
    monte_carlo: dict | None = None
    seconds: float = 0.0

    @property
    def relative_width(self):
        if self.level_lower is None or self.level_upper is None or not np.isfinite(self.level_lower):
            return None
        return (self.level_upper - self.level_lower) / max(abs(self.level_upper), 1e-300)

    def to_dict(self) -> dict:
        lower = self.level_lower
        return {"mode": "lasalle", "proof": self.proof, "gain_set": self.gain_set, "status": self.status,
                "reason": self.reason,
                "level_lower": "inf" if lower is not None and not np.isfinite(lower) else lower,
                "level_upper": self.level_upper, "relative_width": self.relative_width, "witness": self.witness,
                "premises": self.premises, "chain": self.chain, "proper": self.proper,
                "equilibria": self.equilibria, "monte_carlo": self.monte_carlo, "seconds": self.seconds}


def _chain_outcome(ctx, spec) -> dict:
    """The exact identities of the chain (3): name -> status."""
    return {claim: check_zero(expr, tolerances=ctx.tolerances).status for claim, expr in spec.chain(ctx).items()}


def _root_cover(result) -> tuple[dict, str]:
    """The details of the root cover in the equilibria obligation's result, and the name of any other part of it
    (a conjunction: the exact reduction to the root map, say) that is not proved ("" when none)."""
    details = result.details or {}
    if "roots" in details:
        return details, ""
    parts = [details[k] for k in sorted(details) if k.startswith("part")]
    cover = next((p.get("details", {}) for p in parts if "roots" in p.get("details", {})), {})
    other = next((p.get("method", "a part") for p in parts if "roots" not in p.get("details", {})
                  and p.get("verdict") != Verdict.PROVED.value), "")
    return cover, other


def _value_box(V_fn, lo, hi):
    value = V_fn(*[Interval(np.array([a]), np.array([b])) for a, b in zip(lo, hi)])
    return float(value.lo[0]), float(value.hi[0])


def lasalle_region(proof: Proof, gains, *, tolerances: Tolerances = DEFAULT_TOLERANCES, runs: int = 20,
                   seed: int = 0, progress=None) -> LaSalleBracket:
    """The bracket of c* for ``gains`` (see the module docstring), with the premises' verdicts and a seeded
    simulation check: ``runs`` starts sampled inside K_{c_lo} (and as many just above c_hi)."""
    spec = proof.region
    if spec is None:
        raise InputError(f"roa --proof: {proof.id} declares no region of attraction (its V̇ is not a LaSalle "
                         "rate); give --f and --V for your own system")
    started = time.perf_counter()
    ctx = build_context(proof, gains, tolerances=tolerances, progress=progress)
    rate_id = spec.rate(gains) if callable(spec.rate) else spec.rate
    run_obligations(ctx, {rate_id, spec.equilibria})
    rate, roots = ctx.results[rate_id], ctx.results[spec.equilibria]
    out = LaSalleBracket(proof.id, gains.name, "inconclusive", "",
                         premises={rate_id: rate.verdict.value, spec.equilibria: roots.verdict.value})
    done = lambda reason, status="inconclusive": _finish(out, status, reason, started)  # noqa: E731
    if rate.verdict is not Verdict.PROVED:
        return done(f"{rate_id} ({rate.verdict.value}) does not establish V̇ ≤ 0 for every state")
    out.chain = _chain_outcome(ctx, spec)
    if any(status != "proved" for status in out.chain.values()):
        return done("the invariance chain on {V̇ = 0} is not proved: " + ", ".join(
            f"{k}: {v}" for k, v in out.chain.items() if v != "proved"))
    proper, out.proper = spec.proper(ctx)
    if not proper:
        return done(f"V is not shown proper, so its sublevel sets need not be bounded: {out.proper}")
    details, unproved = _root_cover(roots)
    if unproved:
        return done(f"{spec.equilibria}: {unproved} is not proved, so its roots need not be the equilibria")
    if details.get("cover_status") != "complete" or "roots" not in details:
        return done(f"{spec.equilibria}'s root cover is not complete: other equilibria may exist")
    V = spec.lyapunov(ctx)
    states = list(spec.states(ctx))
    V_fn = compile_interval(V, states)
    target = [0.0] * len(states)
    v0 = _value_box(V_fn, target, target)
    for box in details["roots"]:
        lo, hi = spec.state_of_root(ctx, box["lower"], box["upper"])
        value = _value_box(V_fn, lo, hi)
        at_target = all(a <= 0.0 <= b for a, b in zip(box["lower"], box["upper"]))
        mid = [0.5 * (a + b) for a, b in zip(lo, hi)]
        out.equilibria.append({"state": dict(zip(map(str, states), mid)), "target": at_target,
                               "V - V(x*)": [value[0] - v0[1], value[1] - v0[0]]})
    others = [e for e in out.equilibria if not e["target"]]
    if not others:
        out.level_lower = float("inf")
        _simulate(out, ctx, spec, V, states, v0, runs, seed, None)
        return done("no equilibrium but x*: every sublevel set lies in the region of attraction (the theorem's "
                    "global claim)", "global")
    lowest = min(others, key=lambda e: e["V - V(x*)"][1])
    c_lo, c_hi = min(e["V - V(x*)"][0] for e in others), lowest["V - V(x*)"][1]
    out.witness = {**lowest["state"], "V - V(x*)": lowest["V - V(x*)"], "Vdot": 0.0,
                   "meaning": "a closed-loop equilibrium other than x*: it stays, so K_c with c at or above its level "
                              "is not in the region of attraction"}
    if c_hi <= 0:
        return done("an equilibrium other than x* lies at or below V(x*): every K_c with c > 0 holds it",
                    "no level")
    if c_lo <= 0:
        return done("an equilibrium other than x* has V − V(x*) of undecided sign")
    out.level_lower, out.level_upper = c_lo, c_hi
    _simulate(out, ctx, spec, V, states, v0, runs, seed, (c_lo, c_hi, lowest["state"]))
    return done("every K_c with c < c* lies in the region of attraction; c* is V − V(x*) at the equilibrium "
                "nearest in level", "bracketed")


def _finish(out: LaSalleBracket, status: str, reason: str, started: float) -> LaSalleBracket:
    out.status, out.reason, out.seconds = status, reason, time.perf_counter() - started
    return out


def _simulate(out, ctx, spec, V, states, v0, runs: int, seed: int, bracket):
    """Seeded starts with V − V(x*) < c_lo (or, for a global region, in the proof's sampling box), run to the
    horizon of the target's linearisation, all in one stacked integration; a run still on its way there gets ten
    times the horizon. All must converge. As many starts above c_hi are reported too."""
    if runs <= 0:
        return
    loop = spec.loop(ctx)
    rng = np.random.default_rng(seed)
    V_float = sympy.lambdify(states, V, modules="numpy")
    if bracket is None:
        scale = np.asarray(spec.sample_scale(ctx), dtype=float)
        inside = [rng.uniform(-scale, scale) for _ in range(runs)]
        outside = []
    else:
        c_lo, c_hi, e = bracket
        scale = 1.5 * np.maximum(np.abs(np.array(list(e.values()), dtype=float)), 1e-3)
        inside, outside = [], []
        for _ in range(200 * runs):
            if len(inside) >= runs and len(outside) >= runs:
                break
            x = rng.uniform(-scale, scale)
            level = float(V_float(*x)) - 0.5 * (v0[0] + v0[1])
            if level < 0.999 * c_lo and len(inside) < runs:
                inside.append(x)
            elif c_hi < level < 2 * c_hi and len(outside) < runs:
                outside.append(x)
    horizon = horizon_from_linearisation(np.linalg.eigvals(loop.linearisation([0.0] * len(states))), ctx.tolerances)

    def converged(x0, final) -> bool:
        return final is not None and bool(np.max(np.abs(final)) < 1e-3 * max(1.0, float(np.max(np.abs(x0)))))

    starts = inside + outside
    finals = final_states(loop, starts, horizon, tolerances=ctx.tolerances)
    ok = [converged(x, final) for x, final in zip(starts, finals)]
    # a run still on its way at the horizon (a large start converges slower than the linearisation says) gets
    # ten times the horizon in all, as the free-system engine gives it: a slow run is not a disagreement
    slow = [i for i, (good, final) in enumerate(zip(ok, finals)) if not good and final is not None]
    if slow:
        onward = final_states(loop, [finals[i] for i in slow], 9 * horizon, tolerances=ctx.tolerances)
        for i, final in zip(slow, onward):
            ok[i] = converged(starts[i], final)
    inside_ok, outside_ok = ok[:len(inside)], ok[len(inside):]
    out.monte_carlo = {"seed": seed, "horizon": horizon, "runs_extended": len(slow), "extended_horizon": 10 * horizon,
                       "runs_inside": len(inside), "converged_inside": sum(inside_ok),
                       "all_inside_converged": all(inside_ok), "runs_outside": len(outside),
                       "converged_outside": sum(outside_ok),
                       "inside_failures": [list(map(float, x)) for x, ok in zip(inside, inside_ok) if not ok][:3]}
