"""verify split into units on several workers gives the serial report, whatever the split."""

import dataclasses
import json
import time

import pytest
from lyapcert.core.affinity import shared_memo
from lyapcert.core.gainfile import Schema, parse_gain_document
from lyapcert.core.obligation import Kind, Obligation, Proof
from lyapcert.core.results import Result, Verdict
from lyapcert.engine import obligation_units as units_
from lyapcert.engine.execution import Executor, executor
from lyapcert.engine.obligation_units import verify_on
from lyapcert.engine.runner import verify
from lyapcert.registry import get_proof, shipped_gain_files
from lyapcert.core.gainfile import load_gain_file

CALLS: list = []


def _plain(verdict=Verdict.PROVED, message="ok"):
    def check(ctx):
        CALLS.append(message)
        return Result(verdict, "EXACT", message)
    return check


def _peeks_at(other):
    """A check that looks at an undeclared earlier obligation: its verdict depends on whether that ran."""
    def check(ctx):
        CALLS.append(f"peek {other}")
        seen = other in ctx.results
        return Result(Verdict.PROVED if seen else Verdict.INCONCLUSIVE, "LOGIC", f"{other} seen: {seen}")
    return check


def _counts_results(ctx):
    CALLS.append("count")
    return Result(Verdict.PROVED, "LOGIC", f"{len(ctx.results)} earlier results")


def _toy(obligations) -> Proof:
    return Proof(id="toy", title="toy", paper="-", spec="-", schema=Schema(sections={}),
                 build=lambda gains, tolerances: {}, obligations=tuple(obligations))


def _obligation(oid, check, deps=(), slow=False):
    return Obligation(oid, "(1)", "s", "m", Kind.PROOF_STEP, "EXACT", check, depends_on=deps, slow=slow)


class InProcessPool(Executor):
    """Several 'workers' that run one after another in this process: the split and the merge, no Dask."""

    def __init__(self, size):
        super().__init__(f"{size} in-process units", client=object())
        self._size = size

    @property
    def size(self):
        return self._size

    def map(self, function, argument_lists, *, names, on_event=None, on_result=None, priorities=None):
        return [function(*args) for args in argument_lists]


def _gains(proof):
    return parse_gain_document({"proof": proof.id, "name": "t"}, proof.schema, proof.id)


def _report_text(report):
    return [(i, r.verdict, r.message) for i, r in report.results.items()]


@pytest.mark.parametrize("workers", [2, 3, 5])
def test_split_report_is_the_serial_report(workers):
    proof = _toy([
        _obligation("A", _plain(message="A"), slow=True),
        _obligation("B", _plain(message="B"), slow=True),
        _obligation("C", _plain(Verdict.REFUTED, "C"), ("A",), slow=True),
        _obligation("D", _peeks_at("B"), ("A",)),  # serially B has run before D: D sees it
        _obligation("E", _plain(message="E"), ("C", "D")),
        _obligation("F", _counts_results),
    ])
    gains = _gains(proof)
    serial = verify(proof, gains)
    CALLS.clear()
    split = verify_on(InProcessPool(workers), proof, gains)
    assert _report_text(split) == _report_text(serial)
    assert split.results["D"].message == "B seen: True"
    assert split.verdict is serial.verdict is Verdict.REFUTED


def test_a_check_that_peeks_outside_its_unit_is_checked_again_in_order():
    proof = _toy([
        _obligation("A", _plain(message="A"), slow=True),
        _obligation("B", _peeks_at("A")),  # no declared dependency: a unit without A would say "not seen"
    ])
    ids = ["A", "B"]
    units = units_.plan_units(proof, ids, 2, units_.estimated_seconds(proof, ids))
    assert units == [["A"], ["B"]]
    outs = [units_.check_unit(proof, _gains(proof), _tolerances(), u, False)
            for u in units]
    assert units_.faithful_results(ids, units, outs).keys() == {"A"}  # B's unit result is not trusted
    CALLS.clear()
    split = verify_on(InProcessPool(2), proof, _gains(proof))
    assert split.results["B"].message == "A seen: True"
    assert CALLS[-1] == "peek A"  # B checked again here, after A


def _tolerances():
    from lyapcert.core.tolerances import DEFAULT_TOLERANCES
    return DEFAULT_TOLERANCES


def test_units_are_closed_under_dependencies_and_cover_every_obligation():
    proof = _toy([
        _obligation("A", _plain(), slow=True), _obligation("B", _plain(), ("A",)),
        _obligation("C", _plain(), slow=True), _obligation("D", _plain(), ("B", "C"), slow=True),
        _obligation("E", _plain()),
    ])
    ids = units_.selected_ids(proof, None)
    for workers in (1, 2, 3, 4):
        units = units_.plan_units(proof, ids, workers, units_.estimated_seconds(proof, ids))
        assert 1 <= len(units) <= workers
        assert set().union(*map(set, units)) == set(ids)
        for unit in units:
            for oid in unit:
                assert set(proof.obligation(oid).depends_on) <= set(unit)
            assert unit == [i for i in ids if i in unit]  # declaration order
    assert units_.selected_ids(proof, {"D"}) == ["A", "B", "C", "D"]


def test_two_dask_workers_give_the_serial_report_of_a_shipped_set(tmp_path):
    proof = get_proof("ecf-transform")
    gains = load_gain_file(shipped_gain_files(proof.id)[-1], proof.schema, proof.id)
    serial = verify(proof, gains).to_dict()
    with executor(2) as pool:
        split = verify_on(pool, proof, gains, load_proof=get_proof).to_dict()
    strip = lambda body: json.dumps([{k: v for k, v in o.items() if k != "seconds"} for o in body["obligations"]],  # noqa: E731
                                    sort_keys=True, default=str)
    assert strip(split) == strip(serial)
    assert split["verdict"] == serial["verdict"]


# -- links and the default pool: where work runs, never what it gives -----------------------------------------


def _shares(name, seconds):
    """A check that asks a process memo for the work ``name`` (which takes ``seconds`` the first time)."""
    def check(ctx):
        CALLS.append(name)
        _shared_work(name, seconds)
        return Result(Verdict.PROVED, "EXACT", name)
    return check


@shared_memo(maxsize=None)
def _shared_work(name, seconds):
    time.sleep(seconds)
    return name


def _linked_proof(pid, seconds):
    return dataclasses.replace(_toy([
        _obligation("A", _shares(f"scan-{pid}", seconds), slow=True),
        _obligation("B", _plain(message="B"), slow=True),
        _obligation("C", _shares(f"scan-{pid}", seconds), slow=True),  # reuses A's work: no declared dependency
    ]), id=pid)


@pytest.fixture
def own_cache(tmp_path):
    """A cache directory of this test's own: its hints are the ones this test's runs wrote."""
    from lyapcert.core import cache

    yield cache.configure(True, tmp_path / "cache")
    cache.configure(True)


def test_work_shared_through_a_memo_links_the_obligations_and_keeps_them_in_one_unit(own_cache):
    proof = _linked_proof("toy-linked", 1.1)
    units_.verify_on(None, proof, _gains(proof), load_proof=lambda pid: proof)  # in process: learns the links
    ids = ["A", "B", "C"]
    links = units_.learned_links(proof, ids)
    assert links.get("C") == {"A"} and not links.get("B")
    costs = {"A": 1.0, "B": 1.0, "C": 1.0}
    assert units_.plan_units(proof, ids, 2, costs) in ([["A", "B"], ["C"]], [["A"], ["B", "C"]], [["A", "C"], ["B"]])
    assert units_.plan_units(proof, ids, 2, costs, links) == [["A", "C"], ["B"]]


def test_cheap_shared_work_does_not_link(own_cache):
    proof = _linked_proof("toy-cheap", 0.0)
    units_.verify_on(None, proof, _gains(proof), load_proof=lambda pid: proof)
    assert not units_.learned_links(proof, ["A", "B", "C"]).get("C")  # under SHARED_WORK_SECONDS: done twice


def test_a_memo_reused_by_another_proof_or_outside_a_check_links_nothing():
    from lyapcert.core import affinity

    with affinity.running("p", "X"):
        _shared_work("cross", 0.0)
    with affinity.running("q", "Y"):
        _shared_work("cross", 0.0)  # another proof's obligation
    _shared_work("cross", 0.0)  # no obligation running
    assert affinity.take_links("q") == {} and affinity.take_links("p") == {}
    with affinity.running("p", "Z"):
        _shared_work("cross", 0.0)
    assert affinity.take_links("p") == {"Z": {"X": pytest.approx(0.0, abs=0.05)}}


class PendingPool(Executor):
    """The default pool before it has started: ``started`` counts how often it was asked to start."""

    def __init__(self, size):
        super().__init__(f"{size} pending", auto=True, start=self._start, pending_size=size)
        self.started = 0

    def _start(self):
        self.started += 1
        return object()

    @property
    def size(self):
        return self.pending_size

    def map(self, function, argument_lists, *, names, on_event=None, on_result=None, priorities=None):
        self._started()
        return [function(*args) for args in argument_lists]


def test_the_default_pool_starts_only_when_the_estimate_says_a_split_pays(monkeypatch):
    proof = _toy([_obligation("A", _plain(message="A")), _obligation("B", _plain(message="B"))])
    gains = _gains(proof)
    serial = _report_text(verify(proof, gains))
    monkeypatch.setattr(units_, "estimated_seconds", lambda proof, ids, gain_set=None: {"A": 1.0, "B": 1.0})
    monkeypatch.setattr(units_, "split_overhead", lambda pool: 4.0)  # the figure this test needs, set here
    pool = PendingPool(2)
    assert _report_text(verify_on(pool, proof, gains)) == serial
    assert pool.started == 0  # 1.3 s + 4 s split against 2 s here: stays here, no cluster started
    monkeypatch.setattr(units_, "estimated_seconds", lambda proof, ids, gain_set=None: {"A": 60.0, "B": 60.0})
    pool = PendingPool(2)
    assert _report_text(verify_on(pool, proof, gains)) == serial
    assert pool.started == 1
    asked = PendingPool(2)
    asked.auto = False  # --workers 2: split as asked, whatever the estimate
    monkeypatch.setattr(units_, "estimated_seconds", lambda proof, ids, gain_set=None: {"A": 1.0, "B": 1.0})
    assert _report_text(verify_on(asked, proof, gains)) == serial and asked.started == 1


def test_damaged_link_hints_read_as_none(tmp_path):
    from lyapcert.core.hints import read_links

    for text in ("{", "[1, 2]", '{"p/A": [1]}', '{"p/A": {"B": "x", "3": 1}}'):
        (tmp_path / "links.json").write_text(text)
        assert read_links(tmp_path / "links.json") in ({}, {"p/A": {}}, {"p/A": {"3": 1.0}})


def test_a_lazy_local_pool_never_started_starts_no_cluster():
    with executor(2, lazy=True) as pool:
        assert pool.parallel and pool.size == 2 and pool.client is None
    assert pool.client is None


def _grid_value(proof, x, seconds):
    time.sleep(seconds)
    return x * x


def test_a_synthesis_grid_on_the_default_pool_times_its_first_point_before_starting_workers(monkeypatch):
    from lyapcert.engine import execution, synthesis

    proof = _toy([])
    points = [(x, 0.0) for x in range(6)]
    pool = PendingPool(2)
    grid = synthesis.Grid(proof, pool, load_proof=lambda pid: proof)
    assert grid.map(_grid_value, points) == [x * x for x in range(6)]
    assert pool.started == 0  # five more instant points never pay for a cluster
    monkeypatch.setattr(execution, "split_overhead", lambda pool: 0.0)
    slow = [(x, 0.05) for x in range(6)]
    pool = PendingPool(2)
    assert synthesis.Grid(proof, pool, load_proof=lambda pid: proof).map(_grid_value, slow) == [x * x for x in range(6)]
    assert pool.started == 1


def test_once_a_set_ran_both_ways_the_default_takes_the_faster(own_cache, monkeypatch):
    from lyapcert.core.hints import record_hints

    proof = _toy([_obligation("A", _plain(message="A")), _obligation("B", _plain(message="B"))])
    gains = _gains(proof)
    serial = _report_text(verify(proof, gains))
    monkeypatch.setattr(units_, "estimated_seconds", lambda proof, ids, gain_set=None: {"A": 60.0, "B": 60.0})
    record_hints(units_.SET_MODE_HINTS, {"toy/t/here": 10.0, "toy/t/local-2": 15.0})  # the estimate was wrong
    pool = PendingPool(2)
    report = verify_on(pool, proof, gains)
    assert pool.started == 0 and _report_text(report) == serial
    assert report.execution.startswith("in this process (measured 10 s here, 15 s split")
    record_hints(units_.SET_MODE_HINTS, {"toy/t/local-2": 6.0})
    pool = PendingPool(2)
    report = verify_on(pool, proof, gains)
    assert pool.started == 1 and _report_text(report) == serial and report.execution.startswith("split into 2 units")


def test_hints_live_in_the_hints_directory_when_one_is_set(tmp_path, monkeypatch):
    from lyapcert.core import cache
    from lyapcert.core.hints import hints_path, read_hints, record_hints

    monkeypatch.setenv("LYAPCERT_HINTS_DIR", str(tmp_path / "hints"))
    active = cache.configure(True, tmp_path / "cache")
    try:
        record_hints("toy-seconds.json", {"toy/A": 1.25})
        assert hints_path("toy-seconds.json") == tmp_path / "hints" / "toy-seconds.json"
        assert read_hints(tmp_path / "hints" / "toy-seconds.json") == {"toy/A": 1.25}
        assert not (active.directory / "toy-seconds.json").exists()
        monkeypatch.delenv("LYAPCERT_HINTS_DIR")
        assert hints_path("toy-seconds.json") == active.directory / "toy-seconds.json"
        cache.configure(False)
        assert hints_path("toy-seconds.json") is None  # the cache bypassed: nothing measured is kept
    finally:
        cache.configure(True)
