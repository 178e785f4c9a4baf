"""Verify a gain set of the rigid arm from Python and read the evidence.

Run: python examples/verify_rigid_arm.py [GAIN_FILE]
"""

import sys

from lyapcert.core.gainfile import load_gain_file
from lyapcert.registry import get_proof, gains_dir
from lyapcert.engine.runner import exit_status, verify

proof = get_proof("rigid-position-feedback")
path = sys.argv[1] if len(sys.argv) > 1 else gains_dir() / "rigid-position-feedback.refuted.toml"
gains = load_gain_file(path, proof.schema, proof.id)
report = verify(proof, gains)

gamma = report.results["R3"].value
print(f"γ = sup‖∂τg/∂q‖₂ ∈ [{float(gamma['lower']):.10f}, {float(gamma['upper']):.10f}]")
for obligation in proof.obligations:
    result = report.results[obligation.id]
    print(f"{obligation.id:<4} {result.verdict.value:<18} {obligation.label}")
    if result.witness:
        print(f"     witness: {result.witness}")
print("meaning:", report.summary())
sys.exit(exit_status(report))
