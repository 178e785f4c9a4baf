"""Synthesis driver: search gains and free constants for a proof's objective,
re-verify the result through the proof's original obligations, and write the
gain file only when every obligation reaches its required strength.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from lyapcert.core.errors import InputError, LyapcertError
from lyapcert.core.gainfile import dump_gain_document, parse_gain_document
from lyapcert.models.robot_table import urdf_path_rebased
from lyapcert.engine.execution import adaptive_map
from lyapcert.engine.obligation_units import verify_on
from lyapcert.engine.runner import exit_status
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.core.outputs import write_atomic

__all__ = ["Grid", "Synthesis", "SynthesisFailed", "synthesize"]


class SynthesisFailed(LyapcertError, RuntimeError):
    """No gain set was found, or the one found did not re-verify (nothing was written)."""


def _grid_point(load_proof: Callable, proof_id: str, function: Callable, point: tuple):
    """One grid point on a worker: the proof is loaded there by id (a Proof does not travel)."""
    return function(load_proof(proof_id), *point)


@dataclass(frozen=True)
class Grid:
    """Evaluates a search's candidate points: on the pool's workers when it has more than one, else here.

    ``function(proof, *point)`` must be a module-level function of plain arguments (numbers, Fractions, gain
    documents, Tolerances) returning plain data, so that it runs the same wherever it runs; results come back
    in the order of ``points`` whatever order they finish in."""

    proof: object
    pool: object = None  # an engine.execution.Executor, or None
    load_proof: Callable | None = None
    progress: Callable = lambda message: None

    def map(self, function: Callable, points: list, *, what: str = "candidate") -> list:
        points = [tuple(p) for p in points]
        done = [0]

        def arrived(index, value):
            done[0] += 1
            self.progress(f"synthesis: {done[0]}/{len(points)} {what}s evaluated")

        names = [f"{what} {i + 1} {point}" for i, point in enumerate(points)]
        if self.load_proof is None:  # a proof that cannot be loaded on a worker is evaluated here
            return adaptive_map(None, function, [(self.proof, *p) for p in points], names=names, on_result=arrived)
        return adaptive_map(self.pool, _grid_point, [(self.load_proof, self.proof.id, function, p) for p in points],
                            names=names, on_result=arrived)


@dataclass(frozen=True)
class Synthesis:
    objectives: dict  # name -> description (with the math)
    default_objective: str
    #: (proof, base document, objective, options, tolerances, progress, grid) -> (document, evidence); ``grid``
    #: is a Grid that evaluates candidate points, in parallel when the run has workers
    search: Callable
    default_base: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)  # option name -> (description, default)
    #: obligations the synthesized set must meet at their required strength (None: all of them), or a dict of
    #: them per objective (an objective it does not name: all). A proof whose steps are invalid can never meet
    #: all; its synthesized set records the rest as found.
    targets: tuple | dict | None = None


def synthesize(proof, base_document: dict | None, objective: str | None, options: dict, out: Path | None,
               *, force: bool = False, tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None, pool=None,
               load_proof=None, base_path: Path | None = None):
    """Search, re-verify through every obligation (on ``pool``'s workers when given, see
    ``obligation_units.verify_on``) and write ``out``. ``base_path`` is the file the base document was read from:
    an arm's URDF named relative to it is found from there, and written relative to ``out``."""
    if proof.synthesis is None:
        raise InputError(f"proof '{proof.id}' declares no synthesis")
    spec = proof.synthesis
    objective = objective or spec.default_objective
    if objective not in spec.objectives:
        raise InputError(f"--objective: expected one of {', '.join(spec.objectives)}, found '{objective}'")
    unknown = set(options) - set(spec.options)
    if unknown:
        raise InputError(f"unknown synthesis option(s) {', '.join(sorted(unknown))}; known: {', '.join(spec.options)}")
    if out is not None and out.exists() and not force:
        raise InputError(f"--out: {out} exists; pass --force to overwrite it")
    merged = {k: default for k, (_, default) in spec.options.items()} | options
    base = dict(base_document or spec.default_base)
    base["proof"] = proof.id
    base = urdf_path_rebased(base, base_path.parent if base_path is not None else None)
    progress = progress or (lambda message: None)
    grid = Grid(proof, pool, load_proof, progress)
    document, evidence = spec.search(proof, base, objective, merged, tolerances, progress, grid)
    gains = parse_gain_document(document, proof.schema, proof.id, str(out or "<synthesized>"))
    report = verify_on(pool, proof, gains, tolerances=tolerances, progress=progress, load_proof=load_proof)
    declared = spec.targets.get(objective) if isinstance(spec.targets, dict) else spec.targets
    targets = declared if declared is not None else tuple(report.results)
    failing = [i for i in targets if not report.meets_requirement(i)]
    if declared is None and exit_status(report) != 0 or failing:
        raise SynthesisFailed(
            f"the synthesized gains did not re-verify (obligations {', '.join(failing)} below their required "
            "strength); nothing was written"
        )
    document["expected"] = {i: r.verdict.value for i, r in report.results.items()}
    if out is not None:
        document = urdf_path_rebased(document, written_to=out.parent)
        write_atomic(out, dump_gain_document(document, header=evidence.get("header", "")))
    return report, document, evidence
