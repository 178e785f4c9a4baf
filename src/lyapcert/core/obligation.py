"""Obligations, proofs and the context a check runs in.

A proof is a list of named obligations, each a claim of the paper with its
equation label, a statement in words and in math, its kind and a check. The
check is a function ``Context -> Result``; it reads the model objects built
from a gain set and the results of the obligations it depends on.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any, Callable

from lyapcert.core.results import Result, Verdict
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["Kind", "LaSalleRegion", "ObligationRegion", "Obligation", "Proof", "Simulation", "Context", "consequence_of"]


class Kind(str, enum.Enum):
    MODEL_CONSTANT = "model constant"
    HYPOTHESIS = "hypothesis"
    PROOF_STEP = "proof step"
    CONCLUSION = "conclusion"
    SIMULATION_CLAIM = "simulation claim"


#: What a refuted obligation of each kind means for the theorem.
_CONSEQUENCE = {
    Kind.MODEL_CONSTANT: "the paper's constant is wrong",
    Kind.HYPOTHESIS: "a hypothesis of the theorem is not met",
    Kind.PROOF_STEP: "a step of the proof is invalid",
    Kind.CONCLUSION: "the theorem's conclusion is refuted",
    # a simulation claim's witness says what it refutes; one that refutes the conclusion sets refutes_conclusion
    Kind.SIMULATION_CLAIM: "the simulation claim is refuted (its witness says what was shown)",
}


def consequence_of(kind: Kind, result: Result) -> str | None:
    """Plain-language meaning of a result for the theorem, or None if not refuted."""
    if result.verdict is not Verdict.REFUTED:
        return None
    if result.refutes_conclusion:
        return "the theorem's conclusion is refuted"
    if result.caused_by:
        return f"a consequence of {', '.join(result.caused_by)} not being met (the step itself is valid)"
    return _CONSEQUENCE[kind]


@dataclass(frozen=True)
class Obligation:
    id: str
    label: str  # the paper's equation / condition label, e.g. "(4.1)", "Thm 2 (H1)"
    statement: str  # in words
    math: str  # in math (plain text / unicode)
    kind: Kind
    method: str  # EXACT, LMI, REGION, ENCL, LOGIC, SIM (or a combination)
    check: Callable[["Context"], Result]
    depends_on: tuple[str, ...] = ()
    required: Verdict = Verdict.PROVED  # strength needed for `verify` to pass
    slow: bool = False


@dataclass
class Context:
    """Everything a check may read: the built model objects, the gain set,
    the results of earlier obligations, tolerances and a progress callback."""

    proof: "Proof"
    gains: Any  # lyapcert.core.gainfile.GainSet
    objects: dict
    tolerances: Tolerances = DEFAULT_TOLERANCES
    results: dict = field(default_factory=dict)
    progress: Callable[[str], None] = lambda message: None

    def __getattr__(self, name):
        # model objects are reachable as attributes: ctx.model, ctx.loop, ...
        objects = self.__dict__.get("objects", {})
        if name in objects:
            return objects[name]
        raise AttributeError(name)

    def result(self, obligation_id: str) -> Result:
        return self.results[obligation_id]


@dataclass(frozen=True)
class Simulation:
    """The one simulation hook of a proof.

    ``report(ctx)`` integrates the proof's closed loop and returns a dict: ``lines`` (text for the terminal),
    ``summary`` (plain data for --json), ``assumptions`` (name -> text), ``plot(target, title) -> [paths]``,
    ``ok`` (every run confirms the claim) and optionally ``title``. ``figures`` says what --plot names: one
    PNG ``"file"``, or a ``"directory"`` for one PNG per figure group."""

    report: Callable
    figures: str = "directory"

    def __post_init__(self):
        if self.figures not in ("file", "directory"):
            raise ValueError(f"Simulation.figures: expected 'file' or 'directory', found {self.figures!r}")


@dataclass(frozen=True)
class LaSalleRegion:
    """How a set-point proof's own results bound its region of attraction (``engine.lasalle``): the obligation
    whose exact identity gives V̇ ≤ 0 for every state, the one whose complete root cover encloses every
    closed-loop equilibrium, and the pieces only the proof knows."""

    rate: str | Callable  # an obligation id, or gains -> the id (when a variant names it)
    equilibria: str
    lyapunov: Callable  # ctx -> V
    loop: Callable  # ctx -> the closed loop V belongs to
    states: Callable  # ctx -> the loop's states, in order
    #: ctx -> {claim: expression ≡ 0}: on an invariant subset of {V̇ = 0} the loop is at an equilibrium that a
    #: root of the root map gives
    chain: Callable
    #: ctx -> (bool, text): V is proper (radially unbounded), so its sublevel sets are bounded
    proper: Callable
    #: (ctx, lower, upper) -> (lower, upper): the box of the equilibrium state from a root's box
    state_of_root: Callable
    #: ctx -> half-widths of the box whose seeded starts check a global region by simulation
    sample_scale: Callable


@dataclass(frozen=True)
class ObligationRegion:
    """A region of attraction that one of the proof's own obligations certifies (``engine.region_obligation``): the
    obligation's details carry the bracket (level_lower, level_upper, relative_width, witness, inner_ball_radius),
    and the details of ``runs``, a simulation obligation, carry the runs from inside it under "runs"."""

    obligation: str
    runs: str | None = None


@dataclass(frozen=True)
class Proof:
    id: str
    title: str
    paper: str  # bibliographic reference and section/theorem
    spec: str  # spec file and section
    schema: Any  # lyapcert.core.gainfile.Schema
    build: Callable  # (GainSet, Tolerances) -> dict of model objects
    obligations: tuple[Obligation, ...]
    synthesis: Any = None  # lyapcert.engine.synthesis.Synthesis or None
    #: how `lyapcert simulate` runs this proof's closed loop (None: the proof declares no simulation)
    simulation: "Simulation | None" = None
    conclusion: str = ""
    #: proofs that name the same group reuse each other's in-process results (a shared run, an exact
    #: derivation of the same loop), so ``lyapcert check`` runs their gain sets one after another on one worker
    share_group: str | None = None
    #: how ``lyapcert roa --proof`` bounds the region of attraction from this proof's results (None: it does not)
    region: LaSalleRegion | ObligationRegion | None = None

    def obligation(self, obligation_id: str) -> Obligation:
        for obligation in self.obligations:
            if obligation.id == obligation_id:
                return obligation
        raise KeyError(obligation_id)

    def __post_init__(self):
        seen = set()
        for obligation in self.obligations:
            if obligation.id in seen:
                raise ValueError(f"proof {self.id}: duplicate obligation id {obligation.id}")
            for dep in obligation.depends_on:
                if dep not in seen:
                    raise ValueError(
                        f"proof {self.id}: obligation {obligation.id} depends on {dep}, "
                        "which is not declared before it"
                    )
            seen.add(obligation.id)
