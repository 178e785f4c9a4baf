"""verify split into units on several workers gives the serial report, whatever the split."""

import json

import pytest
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
