"""A Ctrl-C swallowed where it was raised (inside a finalizer, or a library's bare except) still stops the run:
the request is recorded, and the runner asks for it again before each obligation."""

import signal

import pytest

from lyapcert.core import interrupt
from lyapcert.core.gainfile import load_gain_file
from lyapcert.engine.runner import build_context, run_obligations
from lyapcert.registry import gains_dir, get_proof


def test_a_swallowed_ctrl_c_stops_the_run_at_the_next_obligation():
    proof = get_proof("ecf-transform")
    ctx = build_context(proof, load_gain_file(gains_dir() / "ecf-transform.paper.toml", proof.schema, proof.id))
    previous = signal.getsignal(signal.SIGINT)
    interrupt.install()
    try:
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass  # swallowed, as a bare except would
        assert interrupt.requested()
        with pytest.raises(KeyboardInterrupt):
            run_obligations(ctx)
        assert ctx.results == {}  # no obligation ran after the request
    finally:
        signal.signal(signal.SIGINT, previous)
        interrupt._REQUESTED = False
