"""A mass-matrix loop's linearisation by complex steps (models.dynamics.MassMatrixLoop.linearisation) is the
Jacobian of ẋ = M⁻¹F that the compiled symbolic derivatives give, to rounding, at equilibria and elsewhere; a loop
with a non-analytic function keeps the symbolic route."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy

from lyapcert.core.gainfile import load_gain_file
from lyapcert.engine.runner import build_context
from lyapcert.models.dynamics import MassMatrixLoop
from lyapcert.registry import get_proof

ROOT = Path(__file__).resolve().parents[1]


def _symbolic(loop: MassMatrixLoop, x) -> np.ndarray:
    return loop.numeric_jacobian()(0.0, np.asarray(x, dtype=float))


def _rigid_loop(gain_file):
    proof = get_proof("rigid-position-feedback")
    return build_context(proof, load_gain_file(gain_file, proof.schema, proof.id)).injection.closed_loop


@pytest.mark.parametrize("gain_file", [ROOT / "proofs/gains/rigid-position-feedback.synthesized.toml",
                                       ROOT / "examples/arm3/rigid-position-feedback.toml"], ids=["paper arm", "arm3"])
def test_complex_steps_give_the_compiled_jacobian_to_rounding(gain_file):
    loop = _rigid_loop(gain_file)
    assert loop._complex_step_applies
    free = loop.mass.free_symbols | loop.force.free_symbols
    assert free <= set(loop.states), "the loop has parameters left free"
    rng = np.random.default_rng(3)
    for x in [np.zeros(len(loop.states))] + [rng.uniform(-2, 2, len(loop.states)) for _ in range(5)]:
        expected = _symbolic(loop, x)
        found = loop.linearisation(x)
        assert np.allclose(found, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())


def test_a_non_analytic_loop_keeps_the_symbolic_route():
    x, v = sympy.symbols("x v", real=True)
    loop = MassMatrixLoop("friction", (x, v), sympy.diag(1, 2 + sympy.cos(x)),
                          sympy.Matrix([v, -x - sympy.Abs(v) * v - sympy.sin(x)]))
    assert not loop._complex_step_applies
    point = np.array([0.3, -0.2])
    assert np.allclose(loop.linearisation(point), _symbolic(loop, point), rtol=1e-14)
    smooth = MassMatrixLoop("pendulum", (x, v), sympy.diag(1, 2 + sympy.cos(x)),
                            sympy.Matrix([v, -x - v ** 3 - sympy.sin(x) * sympy.sqrt(2)]))
    assert smooth._complex_step_applies
    assert np.allclose(smooth.linearisation(point), _symbolic(smooth, point), rtol=1e-12)
