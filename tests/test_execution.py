"""Where the work runs never changes what it returns: in process, on local workers, on a running cluster."""

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lyapcert.engine.execution import ExecutionError, executor

BIN = Path(sys.executable).parent


def lyapcert(*args, env=None, **kwargs):
    return subprocess.run([sys.executable, "-m", "lyapcert.cli", *args], capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, **kwargs)


def _verdicts(directory: Path) -> dict:
    out = {}
    for path in sorted(directory.glob("*.json")):
        body = json.loads(path.read_text())
        out[path.name] = [(o["id"], o["verdict"], o["margin"], o["message"], o["witness"]) for o in body["obligations"]]
    return out


@pytest.fixture(scope="module")
def in_process(tmp_path_factory):
    out = tmp_path_factory.mktemp("one")
    result = lyapcert("check", "--no-cache", "--proof", "ecf-transform", "--workers", "1", "--json", str(out))
    assert result.returncode == 0, result.stderr
    return _verdicts(out)


def test_two_local_workers_give_the_in_process_verdicts(in_process, tmp_path):
    result = lyapcert("check", "--no-cache", "--proof", "ecf-transform", "--workers", "2", "--json", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert "2 local worker processes" in result.stdout
    assert _verdicts(tmp_path) == in_process and len(in_process) == 2


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_check_on_a_running_dask_cluster_matches_in_process(in_process, tmp_path):
    dask = shutil.which("dask", path=str(BIN)) or shutil.which("dask")
    assert dask, "the dask command comes with lyapcert's dependency 'distributed'"
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    processes = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                   "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            processes.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard",
                                               "--no-nanny"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        # waited for in a process of its own, so that no Dask client lives in the test process
        waited = subprocess.run([sys.executable, "-c", "from distributed import Client; "
                                 f"c = Client('{address}', timeout='60s'); c.wait_for_workers(2, timeout=120); c.close()"],
                                capture_output=True, text=True, timeout=300)
        assert waited.returncode == 0, waited.stderr[-2000:]
        result = lyapcert("check", "--no-cache", "--proof", "ecf-transform", "--scheduler", address, "--json", str(tmp_path),
                          timeout=600)
        assert result.returncode == 0, result.stderr
        assert f"cluster at {address} (2 workers)" in result.stdout
        assert _verdicts(tmp_path) == in_process
        env_run = lyapcert("check", "--no-cache", "--proof", "ecf-transform", env={"LYAPCERT_SCHEDULER": address}, timeout=600)
        assert env_run.returncode == 0 and f"cluster at {address}" in env_run.stdout
    finally:
        for process in reversed(processes):  # the workers first, then the scheduler
            process.terminate()
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=20)


def test_a_worker_that_dies_gives_a_clear_error_not_a_missing_result():
    with executor(workers=2) as pool:
        with pytest.raises(ExecutionError, match="the-dying-unit: its worker process died"):
            pool.map(os._exit, [(3,)], names=["the-dying-unit"])
        # the pool still serves, and results come back in submission order
        assert pool.map(pow, [(2, 10), (3, 2), (5, 1)], names=["a", "b", "c"]) == [1024, 9, 5]


def started_after_a_pause(seconds):
    started = time.time()
    time.sleep(seconds)
    return started


def test_the_highest_priorities_start_first_on_idle_workers():
    """The queue order is the priorities' (the check's longest units first), also for the first tasks, which the
    scheduler hands out as they arrive."""
    with executor(workers=2) as pool:
        starts = pool.map(started_after_a_pause, [(0.5,)] * 6, names=[f"unit-{i}" for i in range(6)],
                          priorities=[1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    first_two = sorted(range(6), key=lambda i: starts[i])[:2]
    assert sorted(first_two) == [4, 5]


def test_unreachable_scheduler_and_bad_worker_count_are_input_errors():
    result = lyapcert("check", "--proof", "ecf-transform", "--scheduler", f"tcp://127.0.0.1:{_free_port()}")
    assert result.returncode == 1 and "cannot reach" in result.stderr and "Traceback" not in result.stderr
    for bad in (("--workers", "0"), ("--scheduler", "localhost")):
        result = lyapcert("check", "--proof", "ecf-transform", *bad)
        assert result.returncode == 2 and "Traceback" not in result.stderr and bad[0] in result.stderr


def test_by_default_one_proof_runs_in_process_and_several_on_one_worker_per_core_at_most():
    one = lyapcert("check", "--proof", "ecf-transform")
    assert one.returncode == 0 and "(in process)" in one.stderr.splitlines()[0]
    two = lyapcert("check", "--proof", "ecf-transform", "--proof", "rigid-position-feedback")
    cores = len(os.sched_getaffinity(0))
    expected = "(in process)" if cores == 1 else "(2 local worker processes)"
    assert two.returncode == 0 and expected in two.stderr.splitlines()[0]
    assert "rigid-position-feedback" in two.stdout and "ecf-transform" in two.stdout


def test_progress_lines_in_a_log_and_no_output_after_ctrl_c(tmp_path):
    log = lyapcert("check", "--no-cache", "--proof", "ecf-transform", "--workers", "1")
    assert log.returncode == 0
    lines = log.stderr.splitlines()
    assert any("start ecf-transform.paper" in line for line in lines)
    assert any("done  ecf-transform.paper" in line and "as expected" in line for line in lines)
    out = tmp_path / "json"
    earlier = tmp_path / "junit.xml"
    earlier.write_text("an earlier run's report\n")
    process = subprocess.Popen([sys.executable, "-m", "lyapcert.cli", "check", "--no-cache", "--proof", "ecf-separation",
                                "--json", str(out), "--junit", str(tmp_path / "junit.xml")],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(15)
    process.send_signal(signal.SIGINT)
    try:
        stdout, stderr = process.communicate(timeout=120)
    finally:  # never leave the run to the garbage collector, whatever the outcome
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 130, stderr[-2000:]
    assert "interrupted" in stderr and "Traceback" not in stderr
    assert not out.exists() or not any(out.iterdir())
    assert earlier.read_text() == "an earlier run's report\n"  # neither overwritten nor removed, and flagged:
    assert f"{earlier} is left as an earlier run wrote it" in stderr


def test_list_version_and_help_import_no_proof_machinery():
    code = ("import sys; from lyapcert.cli import main; main(['list']); main(['list']); "
            "print('sympy' in sys.modules, 'cvxpy' in sys.modules)")
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**os.environ, "LYAPCERT_NO_CACHE": "1"})
    assert first.returncode == 0, first.stderr
    assert first.stdout.strip().endswith("False False")  # the shipped listing: nothing heavy imported, no cache
    assert lyapcert("--version").stdout.startswith("lyapcert ")
    as_module = subprocess.run([sys.executable, "-m", "lyapcert", "--version"], capture_output=True, text=True)
    assert as_module.returncode == 0 and as_module.stdout.startswith("lyapcert "), as_module.stderr


def test_synthesis_grid_points_on_two_workers_give_the_in_process_gains(tmp_path):
    """The observer search evaluates its candidates as units: on two local workers it must choose, certify and
    write exactly what the in-process search does."""
    from lyapcert.engine.synthesis import synthesize
    from lyapcert.registry import get_proof

    proof = get_proof("ecf-observer")
    _, here, here_evidence = synthesize(proof, None, None, {"budget": 2}, tmp_path / "here.toml")
    with executor(2) as pool:
        assert pool.size == 2
        _, there, there_evidence = synthesize(proof, None, None, {"budget": 2}, tmp_path / "there.toml", pool=pool,
                                              load_proof=get_proof)
    assert there == here and there_evidence["alpha"] == here_evidence["alpha"]
    assert (tmp_path / "there.toml").read_text() == (tmp_path / "here.toml").read_text()


def test_a_ctrl_c_swallowed_by_a_finaliser_prints_no_traceback(monkeypatch, capsys):
    """numba frees LLVM objects in __del__: a Ctrl-C landing there is recorded and stops the run later, so the
    finaliser's ignored exception is not printed; any other ignored exception still is."""
    import types

    from lyapcert.core import interrupt

    seen = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: seen.append(type(u.exc_value).__name__))
    monkeypatch.setattr(interrupt.signal, "signal", lambda *args: None)  # leave the test runner's SIGINT alone
    interrupt.install()
    monkeypatch.setattr(interrupt, "_REQUESTED", True)
    sys.unraisablehook(types.SimpleNamespace(exc_value=KeyboardInterrupt(), exc_type=KeyboardInterrupt))
    sys.unraisablehook(types.SimpleNamespace(exc_value=ValueError("x"), exc_type=ValueError))
    assert seen == ["ValueError"]
    with pytest.raises(KeyboardInterrupt):
        interrupt.raise_if_requested()


def test_a_batch_of_runs_on_two_workers_gives_the_rows_of_the_runs_in_process():
    """Paper 000's sensitivity runs as a batch: on two Dask workers, every row but its timing is the row the
    runs give in this process, in the same order."""
    from lyapcert.core.gainfile import load_gain_file
    from lyapcert.engine.execution import ambient
    from lyapcert.engine.runner import build_context
    from lyapcert.papers.ecf.sim_checks import _sensitivity_runs
    from lyapcert.registry import get_proof

    proof = get_proof("ecf-separation")
    gains = load_gain_file("proofs/gains/ecf-separation.paper.toml", proof.schema, proof.id)
    untimed = lambda rows: [{k: v for k, v in row.items() if k != "seconds"} for row in rows]  # noqa: E731
    here = untimed(_sensitivity_runs(build_context(proof, gains)))
    with executor(2) as pool, ambient(pool):
        assert not pool.auto  # asked for two workers: the batch is split whatever it costs
        there = untimed(_sensitivity_runs(build_context(proof, gains)))
    assert len(here) == 13 and json.dumps(there, default=str) == json.dumps(here, default=str)
