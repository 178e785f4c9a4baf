"""Find the smallest scalar gain Kp = k·I for which the property R5 (Kp + ∂τg/∂q ⪰ εI for every q)
is proved, by bisection on exact rationals, and compare it with the paper's sufficient condition R4.

Run: python examples/smallest_scalar_gain.py
"""

from fractions import Fraction

from lyapcert.core.gainfile import parse_gain_document
from lyapcert.registry import get_proof
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import verify

proof = get_proof("rigid-position-feedback")


def verdicts(kp: Fraction):
    document = {
        "proof": proof.id,
        "target": {"qd": ["pi/2", 0]},
        "gains": {"Kp": [f"{kp.numerator}/{kp.denominator}"] * 2, "lambda": 1, "k": 5},
    }
    gains = parse_gain_document(document, proof.schema, proof.id)
    report = verify(proof, gains, only={"R4", "R5"})
    return report.results["R4"], report.results["R5"]


low, high = Fraction(1), Fraction(100)
while high - low > Fraction(1, 1000):
    middle = (low + high) / 2
    _, r5 = verdicts(middle)
    if r5.verdict is Verdict.PROVED:
        high = middle
    else:
        low = middle
r4, r5 = verdicts(high)
print(f"smallest k (to 1e-3) with R5 proved: {float(high):.4f}")
print(f"R4 (λmin(Kp) > γ) at that k: {r4.verdict.value}, margin {float(r4.margin):+.4f}")
print(f"R5 margin: {float(r5.margin):+.4f}")
