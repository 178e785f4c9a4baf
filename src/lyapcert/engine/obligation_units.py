"""One gain set's obligations split into units that run on several workers, with the serial verdicts.

``verify`` checks obligations in declaration order, each seeing the results of the earlier ones. A unit here
is a set of obligations closed under ``depends_on``: a worker builds the model and checks the unit's
obligations in that same order. Most checks read only their declared dependencies, so a unit gives each of
them exactly the result a serial run gives. Some checks also look at whether an undeclared earlier
obligation has a result (``"O9" in ctx.results``). Every unit therefore records each lookup of
``ctx.results``. An obligation that looked up an earlier one its unit did not hold, but a serial run
would have held, is checked again in this process, in declaration order, from the first such obligation
on, with the merged results before it. The merged report is the serial report whatever the split, the
number of workers or the scheduler. The split only decides how long that takes.
"""

from __future__ import annotations

import time

from lyapcert.core.cache import active_cache, configure
from lyapcert.core.hints import hints_path, read_hints, record_hints
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.engine.execution import emit
from lyapcert.engine.runner import ProofReport, build_context, check_one, run_obligations, selected_ids, verify

__all__ = ["ReadTrackingResults", "selected_ids", "plan_units", "verify_on", "check_unit", "faithful_results",
           "estimated_seconds", "record_seconds", "PRIOR_SECONDS", "EVERY_EARLIER"]

#: the cost assumed for an obligation never timed on this machine: simulation claims and obligations
#: marked slow are assumed long, the rest short (a scheduling hint only)
PRIOR_SECONDS = {"long": 20.0, "short": 1.0}
#: this machine's seconds per obligation (proof id/obligation id), in the cache directory
OBLIGATION_HINTS = "obligation-seconds.json"
#: the lookup recorded when a check reads all of ctx.results (iterates, counts, copies it)
EVERY_EARLIER = "*"


class ReadTrackingResults(dict):
    """ctx.results that remembers, per reading obligation, which obligation ids it looked up."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.reader: str | None = None
        self.lookups: dict[str, set] = {}

    def _note(self, key):
        if self.reader is not None:
            self.lookups.setdefault(self.reader, set()).add(key)

    def __getitem__(self, key):
        self._note(key)
        return super().__getitem__(key)

    def __contains__(self, key):
        self._note(key)
        return super().__contains__(key)

    def get(self, key, default=None):
        self._note(key)
        return super().get(key, default)

    # reading the whole mapping counts as looking up every earlier obligation
    def __iter__(self):
        self._note(EVERY_EARLIER)
        return super().__iter__()

    def __len__(self):
        self._note(EVERY_EARLIER)
        return super().__len__()

    def keys(self):
        self._note(EVERY_EARLIER)
        return super().keys()

    def values(self):
        self._note(EVERY_EARLIER)
        return super().values()

    def items(self):
        self._note(EVERY_EARLIER)
        return super().items()


def estimated_seconds(proof, ids: list[str]) -> dict:
    """Seconds each obligation took last time on this machine, or the prior for its kind."""
    hints = read_hints(hints_path(OBLIGATION_HINTS))
    by_id = {o.id: o for o in proof.obligations}
    prior = {i: PRIOR_SECONDS["long" if by_id[i].slow or by_id[i].method == "SIM" else "short"] for i in ids}
    return {i: hints.get(f"{proof.id}/{i}", prior[i]) for i in ids}


def record_seconds(proof, results: dict) -> None:
    record_hints(OBLIGATION_HINTS, {f"{proof.id}/{i}": r.seconds for i, r in results.items()})


def plan_units(proof, ids: list[str], workers: int, costs: dict) -> list[list[str]]:
    """At most ``workers`` units, each closed under depends_on, balanced by estimated seconds (longest
    first, each to the unit that stays lightest). A unit repeats the dependencies it shares with another."""
    order = {i: n for n, i in enumerate(ids)}
    units: list[set] = [set() for _ in range(max(1, workers))]
    for obligation_id in sorted(ids, key=lambda i: (-costs[i], order[i])):
        if any(obligation_id in unit for unit in units):
            continue
        needed = set(selected_ids(proof, {obligation_id}))

        def load_with(unit):
            return sum(costs[i] for i in unit | needed)

        min(units, key=load_with).update(needed)
    return [sorted(unit, key=order.get) for unit in units if unit]


def check_unit(proof_ref, gains, tolerances, ids: list[str], cache_enabled: bool) -> dict:
    """Runs on a worker: build the model and check ``ids`` in declaration order. Returns the results and
    what each obligation looked up in ctx.results. ``proof_ref``: the proof, or (loader, proof id), so that
    a worker imports only the module of a shipped proof."""
    if (active_cache() is not None) != cache_enabled:
        configure(cache_enabled)
    started = time.perf_counter()
    proof = proof_ref[0](proof_ref[1]) if isinstance(proof_ref, tuple) else proof_ref
    ctx = build_context(proof, gains, tolerances=tolerances)
    ctx.results = ReadTrackingResults()
    wanted = set(ids)
    for obligation in proof.obligations:
        if obligation.id not in wanted:
            continue
        ctx.results.reader = obligation.id
        result = check_one(ctx, obligation)
        ctx.results.reader = None
        ctx.results[obligation.id] = result
        emit({"event": "obligation", "id": obligation.id, "seconds": result.seconds, "verdict": result.verdict.value})
    return {"results": {i: dict.__getitem__(ctx.results, i) for i in ids},
            "lookups": {k: sorted(v) for k, v in ctx.results.lookups.items()}, "seconds": time.perf_counter() - started}


def faithful_results(ids: list[str], units: list[list[str]], outs: list[dict]) -> dict:
    """For each obligation, a result from a unit where every earlier obligation it looked up was in the unit
    and itself faithful there: the result a serial run gives. Obligations with none are left out."""
    position = {i: n for n, i in enumerate(ids)}
    trusted: dict = {}
    for unit, out in zip(units, outs):
        sound: set = set()
        for obligation_id in unit:  # declaration order
            looked_up = set(out["lookups"].get(obligation_id, ()))
            if EVERY_EARLIER in looked_up:
                looked_up |= set(ids)
            earlier = [k for k in looked_up if position.get(k, len(ids)) < position[obligation_id]]
            if all(k in sound for k in earlier):
                sound.add(obligation_id)
                trusted.setdefault(obligation_id, out["results"][obligation_id])
    return trusted


def verify_on(pool, proof, gains, *, tolerances=DEFAULT_TOLERANCES, progress=None, only: set | None = None,
              on_result=None, load_proof=None) -> ProofReport:
    """``runner.verify``, with the obligations split over ``pool``'s workers when it has several.

    ``load_proof``: a function id -> proof that a worker can call (the registry's get_proof) to import only
    the proof's own module; without it the proof itself is sent. The report is the serial report."""
    if pool is None or pool.client is None or pool.size < 2:
        return verify(proof, gains, tolerances=tolerances, progress=progress, only=only, on_result=on_result)
    started = time.perf_counter()
    say = progress or (lambda message: None)
    ids = selected_ids(proof, only)
    units = plan_units(proof, ids, pool.size, estimated_seconds(proof, ids))
    say(f"{proof.id}: {len(ids)} obligations in {len(units)} units on {pool.where}")

    def on_event(event):
        if event.get("event") == "obligation":
            say(f"{event['id']}: {event['verdict']} ({event['seconds']:.1f} s)")

    reference = (load_proof, proof.id) if load_proof is not None else proof
    outs = pool.map(check_unit, [(reference, gains, tolerances, unit, active_cache() is not None) for unit in units],
                    names=[f"{proof.id} [{', '.join(unit)}]" for unit in units], on_event=on_event,
                    priorities=[float(len(unit)) for unit in units])
    results = _merged(proof, gains, tolerances, progress, ids, faithful_results(ids, units, outs))
    if load_proof is not None:  # a shipped proof: its times are this machine's hints for the next split
        record_seconds(proof, results)
    if on_result is not None:
        for obligation_id, result in results.items():
            on_result(proof.obligation(obligation_id), result)
    return ProofReport(proof, gains, results, tolerances, time.perf_counter() - started,
                       selection=sorted(only) if only else None)


def _merged(proof, gains, tolerances, progress, ids, trusted) -> dict:
    """The trusted results in declaration order; from the first obligation without one, the serial run here."""
    results = {}
    for n, obligation_id in enumerate(ids):
        if obligation_id not in trusted:
            (progress or (lambda message: None))(
                f"{proof.id}: {obligation_id} looked up an obligation its unit did not check; "
                f"checking it and the {len(ids) - n - 1} after it here, in order")
            ctx = build_context(proof, gains, tolerances=tolerances, progress=progress)
            ctx.results.update(results)
            run_obligations(ctx, set(ids))
            return {i: ctx.results[i] for i in ids}
        results[obligation_id] = trusted[obligation_id]
    return results
