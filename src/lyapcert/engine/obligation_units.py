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

The split keeps *linked* obligations in one unit: those that looked up another's result, and those that
reused work another made in a process memo (``core.affinity``), as observed in earlier runs on this
machine. With the default pool (``Executor.auto``) a set is split only when the estimate says it pays:
each worker also imports, derives and warms its caches again.
"""

from __future__ import annotations

import dataclasses
import time

from lyapcert.core.affinity import current, take_links
from lyapcert.core.cache import active_cache, configure
from lyapcert.core.hints import hints_path, read_hints, read_links, record_hints, record_links, shipped_hints, shipped_links
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.engine.execution import SPLIT_SLOWDOWN, emit, in_worker_process, pool_key, record_split_overhead, split_overhead
from lyapcert.engine.runner import ProofReport, build_context, check_one, run_obligations, selected_ids, verify

__all__ = ["ReadTrackingResults", "selected_ids", "plan_units", "verify_on", "check_unit", "faithful_results",
           "estimated_seconds", "record_seconds", "timing_key", "unmeasured", "ARM_KEY", "learned_links", "split_estimate",
           "PRIOR_SECONDS", "EVERY_EARLIER"]

#: the cost assumed for an obligation never timed on this machine: simulation claims and obligations
#: marked slow are assumed long, the rest short (a scheduling hint only)
PRIOR_SECONDS = {"long": 20.0, "short": 1.0}
#: this machine's seconds per obligation (proof id/obligation id), in the cache directory
OBLIGATION_HINTS = "obligation-seconds.json"
#: the lookup recorded when a check reads all of ctx.results (iterates, counts, copies it)
EVERY_EARLIER = "*"
#: which obligations of a proof were linked (looked up or reused each other's work), in the cache directory
OBLIGATION_LINKS = "obligation-links.json"
#: the weight of a link that records a lookup of another obligation's result: larger than any shared work, so
#: the two stay in one unit (apart, the lookup would make the merge check the obligation again here)
LOOKED_UP = 1e9
#: the wall seconds of whole runs of a gain set, in this process and split (proof/set/mode), in the cache directory:
#: once a set has run both ways on this machine, the default takes the faster
SET_MODE_HINTS = "set-mode-seconds.json"
#: shared work cheaper than this is done again by each unit rather than keeping its obligations together
SHARED_WORK_SECONDS = 1.0


class ReadTrackingResults(dict):
    """ctx.results that remembers, per reading obligation, which obligation ids it looked up."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.lookups: dict[str, set] = {}

    def _note(self, key):
        running = current()
        reader = running[1] if running is not None else None
        if reader is not None:
            self.lookups.setdefault(reader, set()).add(key)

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


#: the prefix of an own arm's hint keys: its obligations' seconds depend on the arm, not on the gain set's name
ARM_KEY = "arm:"


def timing_key(gains) -> str:
    """The key of a gain set's hints: its name for the proof's own plant; for an arm of your own, the arm
    (robot_table.arm_digest: its [model] table and the URDF's bytes), since one proof on a 6-joint arm takes tens
    of times what it takes on the paper's 2-link arm, whatever the gain file is called."""
    from lyapcert.models.robot_table import arm_digest, own_arm_table

    table = own_arm_table(gains)
    if table is None:
        return gains.name
    digest = arm_digest(table, gains.path)
    return ARM_KEY + (digest[:16] if digest else "unreadable")


def estimated_seconds(proof, ids: list[str], gain_set: str | None = None) -> dict:
    """Seconds each obligation took last time on this machine (for this gain set, else for any set of the
    proof: sets differ in scope), as shipped for the shipped sets, or the prior for its kind. For an arm of your
    own (``gain_set`` a timing_key of an arm) only that arm's own figures count: the proof's are of the paper's
    arm; an obligation never timed on it takes the prior (``unmeasured`` names them)."""
    hints = shipped_hints(OBLIGATION_HINTS) | read_hints(hints_path(OBLIGATION_HINTS))
    by_id = {o.id: o for o in proof.obligations}
    prior = {i: PRIOR_SECONDS["long" if by_id[i].slow or by_id[i].method == "SIM" else "short"] for i in ids}
    if gain_set is not None and gain_set.startswith(ARM_KEY):
        return {i: hints.get(f"{proof.id}/{gain_set}/{i}", prior[i]) for i in ids}
    return {i: hints.get(f"{proof.id}/{gain_set}/{i}", hints.get(f"{proof.id}/{i}", prior[i])) for i in ids}


def unmeasured(proof, ids: list[str], gain_set: str | None) -> list[str]:
    """The obligations of an own arm's set (``gain_set`` a timing_key) with no figure of that arm on this machine:
    their estimate is a prior, not a measurement. Empty for the proof's own plant (its sets ship timings)."""
    if gain_set is None or not gain_set.startswith(ARM_KEY):
        return []
    hints = shipped_hints(OBLIGATION_HINTS) | read_hints(hints_path(OBLIGATION_HINTS))
    return [i for i in ids if f"{proof.id}/{gain_set}/{i}" not in hints]


def record_seconds(proof, results: dict, gain_set: str | None = None, slowdown: float = 1.0) -> None:
    """Keep each result's seconds as this machine's hint, in this process's terms (``slowdown``: how much
    slower the results ran, on workers side by side), for the gain set and for the proof. An own arm's
    (``gain_set`` a timing_key) are kept for that arm only: they say nothing of the paper's arm."""
    seconds = {i: r.seconds / slowdown for i, r in results.items()}
    own_arm = gain_set is not None and gain_set.startswith(ARM_KEY)
    record_hints(OBLIGATION_HINTS, ({} if own_arm else {f"{proof.id}/{i}": s for i, s in seconds.items()})
                 | ({f"{proof.id}/{gain_set}/{i}": s for i, s in seconds.items()} if gain_set else {}))


def learned_links(proof, ids: list[str]) -> dict[str, set]:
    """The links earlier runs on this machine observed among ``ids`` that keep obligations in one unit
    (obligation -> linked obligations): every lookup, and work shared that took SHARED_WORK_SECONDS or more."""
    links = shipped_links(OBLIGATION_LINKS) | read_links(hints_path(OBLIGATION_LINKS))
    wanted, prefix = set(ids), f"{proof.id}/"
    out: dict[str, set] = {}
    for key, names in links.items():
        if key.startswith(prefix) and key[len(prefix):] in wanted:
            kept = {n for n, seconds in names.items() if seconds >= SHARED_WORK_SECONDS}
            out[key[len(prefix):]] = set(ids) if EVERY_EARLIER in kept else kept & wanted
    return out


def _record_links(proof, lookups: dict, reused: list[dict]) -> None:
    """Keep this run's links: ``lookups`` (obligation -> ids it looked up) and ``reused`` (core.affinity's
    obligation -> {maker: seconds}, one per process)."""
    observed: dict[str, dict[str, float]] = {}
    for makers in reused:
        for obligation_id, found in makers.items():
            kept = observed.setdefault(obligation_id, {})
            for maker, seconds in found.items():
                kept[maker] = max(kept.get(maker, 0.0), seconds)
    for obligation_id, found in lookups.items():
        observed.setdefault(obligation_id, {}).update({k: LOOKED_UP for k in found})
    record_links(OBLIGATION_LINKS, {f"{proof.id}/{k}": {n: s for n, s in v.items() if n != k}
                                    for k, v in observed.items()})


def _groups(ids: list[str], links: dict) -> list[set]:
    """The obligations linked directly or through others, as sets (the connected components)."""
    parent = {i: i for i in ids}

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, linked in links.items():
        for b in linked:
            if a in parent and b in parent:
                parent[root(a)] = root(b)
    groups: dict[str, set] = {}
    for i in ids:
        groups.setdefault(root(i), set()).add(i)
    return list(groups.values())


def plan_units(proof, ids: list[str], workers: int, costs: dict, links: dict | None = None) -> list[list[str]]:
    """At most ``workers`` units, each closed under depends_on and ``links``, balanced by estimated seconds
    (the costliest group first, each to the unit that stays lightest). A unit repeats the dependencies it
    shares with another."""
    order = {i: n for n, i in enumerate(ids)}
    units: list[set] = [set() for _ in range(max(1, workers))]
    groups = _groups(ids, links or {})
    for group in sorted(groups, key=lambda g: (-sum(costs[i] for i in g), min(order[i] for i in g))):
        if all(any(i in unit for unit in units) for i in group):
            continue
        needed = set(selected_ids(proof, group))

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
        result = check_one(ctx, obligation)
        ctx.results[obligation.id] = result
        emit({"event": "obligation", "id": obligation.id, "seconds": result.seconds, "verdict": result.verdict.value})
    return {"results": {i: dict.__getitem__(ctx.results, i) for i in ids},
            "lookups": {k: sorted(v) for k, v in ctx.results.lookups.items()}, "reused": take_links(proof.id),
            "seconds": time.perf_counter() - started}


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


def split_estimate(costs: dict, units: list[list[str]], overhead: float) -> tuple[float, float]:
    """(seconds in this process, seconds split into ``units``) as estimated from this machine's hints."""
    here = sum(costs.values())
    split = SPLIT_SLOWDOWN * max(sum(costs[i] for i in unit) for unit in units) + overhead
    return here, split


def verify_on(pool, proof, gains, *, tolerances=DEFAULT_TOLERANCES, progress=None, only: set | None = None,
              on_result=None, load_proof=None) -> ProofReport:
    """``runner.verify``, with the obligations split over ``pool``'s workers when it has several (and, for
    the default pool, when the split is estimated to pay).

    ``load_proof``: a function id -> proof that a worker can call (the registry's get_proof) to import only
    the proof's own module; without it the proof itself is sent. The report is the serial report."""
    say = progress or (lambda message: None)
    ids = selected_ids(proof, only)
    if pool is None or not pool.parallel or pool.size < 2:
        return _here(proof, gains, tolerances, progress, only, on_result, load_proof, "in this process")
    key = timing_key(gains)
    costs = estimated_seconds(proof, ids, key)
    units = plan_units(proof, ids, pool.size, costs, learned_links(proof, ids))
    if len(units) < 2:
        return _here(proof, gains, tolerances, progress, only, on_result, load_proof,
                     "in this process (its obligations are linked: one unit)")
    here, split = split_estimate(costs, units, split_overhead(pool))
    modes = read_hints(hints_path(SET_MODE_HINTS)) if only is None else {}
    split_mode = f"{proof.id}/{key}/{pool_key(pool)}"
    here_seen, split_seen = modes.get(f"{proof.id}/{key}/here"), modes.get(split_mode)
    here, split = here_seen or here, split_seen or split
    basis = "measured" if here_seen and split_seen else "estimated"
    # an own arm's obligations never timed on this machine have only a prior for their kind: a figure printed
    # from it would be a guess (the paper's arm took 2 s where a 6-joint arm takes a minute)
    guessed = unmeasured(proof, ids, key) if not (here_seen and split_seen) else []
    estimate_text = (f"no estimate for this arm yet: {len(guessed)} of its {len(ids)} obligations never ran on this "
                     "machine; this run's times are kept for the next" if guessed else
                     f"{basis} {here:.0f} s here, {split:.0f} s split over {pool.size} workers")
    if pool.auto and split >= here:
        return _here(proof, gains, tolerances, progress, only, on_result, load_proof, f"in this process ({estimate_text})")
    started = time.perf_counter()
    say(f"{proof.id}: {len(ids)} obligations in {len(units)} units on {pool.where}")

    def on_event(event):
        if event.get("event") == "obligation":
            say(f"{event['id']}: {event['verdict']} ({event['seconds']:.1f} s)")

    reference = (load_proof, proof.id) if load_proof is not None else proof
    outs = pool.map(check_unit, [(reference, gains, tolerances, unit, active_cache() is not None) for unit in units],
                    names=[f"{proof.id} [{', '.join(unit)}]" for unit in units], on_event=on_event,
                    priorities=[float(len(unit)) for unit in units])
    mapped = time.perf_counter() - started
    results = _merged(proof, gains, tolerances, progress, ids, faithful_results(ids, units, outs))
    if load_proof is not None:  # a shipped proof: its times and links are this machine's hints for the next split
        record_seconds(proof, results, key, slowdown=SPLIT_SLOWDOWN)
        lookups: dict = {}
        for out in outs:
            for obligation_id, found in out["lookups"].items():
                lookups.setdefault(obligation_id, set()).update(found)
        _record_links(proof, lookups, [out["reused"] for out in outs])
        record_split_overhead(pool, mapped - max(out["seconds"] for out in outs))
        if only is None:
            record_hints(SET_MODE_HINTS, {split_mode: time.perf_counter() - started})
    if on_result is not None:
        for obligation_id, result in results.items():
            on_result(proof.obligation(obligation_id), result)
    estimate = ("as asked" if not pool.auto else estimate_text if guessed
                else f"{basis} {split:.0f} s against {here:.0f} s here")
    return ProofReport(proof, gains, results, tolerances, time.perf_counter() - started,
                       selection=sorted(only) if only else None,
                       execution=f"split into {len(units)} units on {pool.where} ({estimate})")


def _here(proof, gains, tolerances, progress, only, on_result, load_proof, where: str) -> ProofReport:
    """``runner.verify`` in this process; for a shipped proof, its times and links become hints."""
    tracking = ReadTrackingResults()
    report = verify(proof, gains, tolerances=tolerances, progress=progress, only=only, on_result=on_result,
                    results=tracking)
    results = dict(tracking.items())
    if load_proof is not None:
        key = timing_key(gains)
        record_seconds(proof, results, key)
        _record_links(proof, tracking.lookups, [take_links(proof.id)])
        if only is None:
            # a set of `check` ran beside another on the other worker: in its own terms, as a verify would run it
            slowdown = SPLIT_SLOWDOWN if in_worker_process() else 1.0
            record_hints(SET_MODE_HINTS, {f"{proof.id}/{key}/here": report.seconds / slowdown})
    else:
        take_links(proof.id)
    (progress or (lambda message: None))(f"{proof.id}: {where}")
    return dataclasses.replace(report, results=results, execution=where)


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
