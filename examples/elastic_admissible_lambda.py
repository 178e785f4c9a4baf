"""For the elastic joint with link-position feedback (paper 003, Theorem 3): the admissible
interval of λ (P_m ≻ 0, obligation L8) for a given Kp, and what happens on either side of it.

Run: python examples/elastic_admissible_lambda.py [KP]
"""

import sys
from fractions import Fraction

from lyapcert.core.gainfile import parse_gain_document
from lyapcert.registry import get_proof
from lyapcert.engine.runner import verify

proof = get_proof("elastic-link-feedback")
kp = Fraction(sys.argv[1]) if len(sys.argv) > 1 else Fraction(20)


def report_for(lam):
    document = {"proof": proof.id, "name": f"lambda-{lam}", "target": {"qd": "pi"},
                "gains": {"Kp": str(kp), "Kd": 5, "lambda": str(lam)}}
    gains = parse_gain_document(document, proof.schema, proof.id)
    return verify(proof, gains, only={"L8", "L10"})


upper = report_for(Fraction(1, 10)).results["L8"].value["admissible_lambda"][1]
print(f"Kp = {kp}: P_m ≻ 0 needs 0 < λ < {upper} ≈ {float(upper):.6f}")
for lam in (upper / 2, upper * Fraction(11, 10)):
    report = report_for(lam)
    print(f"λ = {float(lam):.4f}: L8 {report.results['L8'].verdict.value:<8} L10 {report.results['L10'].verdict.value:<8}"
          f" {report.results['L10'].message[:90]}")
