"""Verify a gain set against every obligation of a proof, and judge the run.

Obligations run in declaration order (dependencies come first); each check
sees the results of the earlier ones. A check that raises is reported as
``inconclusive`` with the error, never as a pass.
"""

from __future__ import annotations

import hashlib
import json
import platform
import time
import traceback
from dataclasses import dataclass, field

from lyapcert.core.affinity import running
from lyapcert.core.errors import InternalInconsistency, LyapcertError
from lyapcert.core.gainfile import GainSet
from lyapcert.core.obligation import Context, Proof, consequence_of
from lyapcert.core.interrupt import raise_if_requested
from lyapcert.core.offline import recording
from lyapcert.core.results import Result, Verdict, jsonable
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.core.version import __version__

__all__ = ["ProofReport", "build_context", "check_one", "run_obligations", "selected_ids", "verify", "exit_status", "versions", "digest_of"]

RESULT_FORMAT = "lyapcert-result/1"


def versions() -> dict:
    import cvxpy
    import flint
    import numpy
    import scipy
    import symengine
    import sympy

    return {
        "lyapcert": __version__,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "sympy": sympy.__version__,
        "python-flint": flint.__version__,
        "symengine": symengine.__version__,
        "cvxpy": cvxpy.__version__,
    }


@dataclass
class ProofReport:
    proof: Proof
    gains: GainSet
    results: dict  # obligation id -> Result
    tolerances: Tolerances
    seconds: float
    versions: dict = field(default_factory=versions)
    selection: list | None = None  # the obligations asked for (--only), None for all
    #: where the obligations ran and why (for the text report only: it never enters a result or its digest)
    execution: str = "in this process"

    def _checked(self):
        return [o for o in self.proof.obligations if o.id in self.results]

    def meets_requirement(self, obligation_id: str) -> bool:
        obligation = self.proof.obligation(obligation_id)
        return self.results[obligation_id].verdict.at_least(obligation.required)

    @property
    def verdict(self) -> Verdict:
        """Overall: refuted if any obligation is refuted; proved only if all are
        at their required strength and every one that requires proof is proved."""
        verdicts = [r.verdict for r in self.results.values()]
        if Verdict.REFUTED in verdicts:
            return Verdict.REFUTED
        if all(self.meets_requirement(i) for i in self.results):
            return Verdict.PROVED if all(v is Verdict.PROVED for v in verdicts) else Verdict.HOLDS_NUMERICALLY
        return Verdict.INCONCLUSIVE

    def expectation_mismatches(self) -> list[tuple[str, str, str]]:
        """(id, expected, actual) for every obligation whose verdict differs
        from the gain file's expectation (or, with no expectation, misses its
        required strength)."""
        out = []
        for obligation in self._checked():
            result = self.results[obligation.id]
            expected = self.gains.expected.get(obligation.id)
            if expected is not None:
                if result.verdict is not expected:
                    out.append((obligation.id, expected.value, result.verdict.value))
            elif not result.verdict.at_least(obligation.required):
                out.append((obligation.id, f"at least {obligation.required.value}", result.verdict.value))
        return out

    def summary(self) -> dict:
        hypotheses, steps, conclusion, consequences = [], [], [], []
        for obligation in self._checked():
            result = self.results[obligation.id]
            meaning = consequence_of(obligation.kind, result)
            if meaning is None:
                continue
            if "conclusion" in meaning:
                conclusion.append(obligation.id)
            elif result.caused_by:
                consequences.append(obligation.id)
            elif "hypothesis" in meaning or "constant" in meaning:
                hypotheses.append(obligation.id)
            else:
                steps.append(obligation.id)
        return {
            "hypotheses_not_met": hypotheses,
            "proof_steps_invalid": steps,
            "conclusion_refuted_by": conclusion,
            "refuted_as_consequences": consequences,
        }

    def to_dict(self) -> dict:
        obligations = []
        for obligation in self._checked():
            result = self.results[obligation.id]
            entry = {
                "id": obligation.id,
                "label": obligation.label,
                "statement": obligation.statement,
                "math": obligation.math,
                "kind": obligation.kind.value,
                "method": obligation.method,
                "depends_on": list(obligation.depends_on),
                "required": obligation.required.value,
                "consequence": consequence_of(obligation.kind, result),
                "expected": self.gains.expected[obligation.id].value if obligation.id in self.gains.expected else None,
            }
            entry.update(result.to_dict())
            obligations.append(entry)
        body = {
            "format": RESULT_FORMAT,
            "proof": self.proof.id,
            "title": self.proof.title,
            "paper": self.proof.paper,
            "gain_set": {"name": self.gains.name, "path": self.gains.path, "document": jsonable(self.gains.raw),
                         "sha256": self.gains.sha256, "text": self.gains.source},
            "selection": self.selection,
            "verdict": self.verdict.value,
            "summary": self.summary(),
            "obligations": obligations,
            "tolerances": self.tolerances.to_dict(),
            "versions": self.versions,
            "seconds": round(self.seconds, 3),
        }
        body["digest"] = digest_of(body)
        return body


def digest_of(body: dict) -> str:
    """SHA-256 of the canonical JSON of a result without its digest field."""
    payload = {k: v for k, v in body.items() if k != "digest"}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def build_context(proof: Proof, gains: GainSet, *, tolerances: Tolerances = DEFAULT_TOLERANCES,
                  progress=None) -> Context:
    say = progress or (lambda message: None)
    say(f"{proof.id}: building the model")
    return Context(proof, gains, proof.build(gains, tolerances), tolerances, {}, say)


def run_obligations(ctx: Context, only: set | None = None, on_result=None) -> None:
    """Check obligations in order (``only``: these and their dependencies).

    ``on_result(obligation, result)`` is called after each check (progress reporting)."""
    proof = ctx.proof
    total = len(proof.obligations)
    wanted = set(selected_ids(proof, only))
    for index, obligation in enumerate(proof.obligations, 1):
        if obligation.id in ctx.results or obligation.id not in wanted:
            continue
        ctx.progress(f"[{index}/{total}] {obligation.id} {obligation.label}")
        result = check_one(ctx, obligation)
        ctx.results[obligation.id] = result
        if on_result is not None:
            on_result(obligation, result)


def check_one(ctx: Context, obligation) -> Result:
    """One obligation's check, timed; an error becomes an inconclusive result that says so, never a pass."""
    raise_if_requested()  # a Ctrl-C swallowed inside the previous check still stops the run here
    t0 = time.perf_counter()
    log: list = []
    try:
        with recording() as log, running(ctx.proof.id, obligation.id):
            result = obligation.check(ctx)
    except InternalInconsistency as exc:  # reported, never an aborted run: the report says which checks disagree
        result = Result(Verdict.INCONCLUSIVE, obligation.method,
                        f"internal inconsistency, not a verdict: {exc} (two of lyapcert's checks disagree)",
                        details={"internal_inconsistency": str(exc)})
    except (LyapcertError, ArithmeticError, ValueError, TypeError, RuntimeError) as exc:
        result = Result(Verdict.INCONCLUSIVE, obligation.method,
                        f"check failed with {type(exc).__name__}: {exc}",
                        details={"traceback": traceback.format_exc(limit=4)})
    result.seconds = time.perf_counter() - t0
    if log and not result.lmi_solves:
        result.lmi_solves = log
    return result


def verify(proof: Proof, gains: GainSet, *, tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None,
           only: set | None = None, on_result=None, results: dict | None = None) -> ProofReport:
    """Check every obligation of ``proof`` (or ``only`` these and their dependencies) against ``gains``, in
    this process (``engine.obligation_units.verify_on`` splits them over workers). ``results``: the empty mapping
    the checks write their results into (one that records what they look up, say)."""
    started = time.perf_counter()
    ctx = build_context(proof, gains, tolerances=tolerances, progress=progress)
    if results is not None:
        ctx.results = results
    run_obligations(ctx, only, on_result)
    return ProofReport(proof, gains, ctx.results, tolerances, time.perf_counter() - started,
                       selection=sorted(only) if only else None)


def selected_ids(proof: Proof, only: set | None) -> list[str]:
    """The obligations a run checks (``only`` and their transitive dependencies), in declaration order."""
    if only is None:
        return [o.id for o in proof.obligations]
    wanted = set(only)
    for obligation in reversed(proof.obligations):  # a dependency is declared before what needs it
        if obligation.id in wanted:
            wanted.update(obligation.depends_on)
    return [o.id for o in proof.obligations if o.id in wanted]


def exit_status(report: ProofReport) -> int:
    """0: every obligation at its required strength; 1: any refuted;
    3: any below its required strength (inconclusive) and none refuted."""
    verdicts = [r.verdict for r in report.results.values()]
    if Verdict.REFUTED in verdicts:
        return 1
    if all(report.meets_requirement(i) for i in report.results):
        return 0
    return 3
