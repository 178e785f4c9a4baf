"""For paper 000's constrained example: which observer gains (G1o, G2o) meet condition (2) of Theorem 1,
globally (any P, O14-free) and on box(W) (O15), and how fast the exact error dynamics decay on
w̄ ≤ W², |u1| ≤ U (O16). The gains are the spec's suggested settings plus the paper's.

Run: python examples/ecf_observer_gains.py [W] [U]
"""

import sys

from lyapcert.core.gainfile import parse_gain_document
from lyapcert.registry import get_proof
from lyapcert.engine.runner import verify

proof = get_proof("ecf-observer")
W = sys.argv[1] if len(sys.argv) > 1 else "3"
U = sys.argv[2] if len(sys.argv) > 2 else "20"
print(f"box: |ẋ2|, |v̂| ≤ {W}, |u1| ≤ {U}")
print(f"{'G1o':>5} {'G2o':>5}  {'global (free P)':<16} {'box(W)':<10} {'largest W':>10}  {'refined':<10} {'decay α*':>9}")
for g1, g2 in ((-7, "11/2"), (-1, "9/2"), (1, 4), (2, 6), ("1/2", 3), (5, 5)):
    document = {"proof": proof.id, "name": f"{g1},{g2}", "gains": {"G1o": g1, "G2o": g2},
                "reference": {"kind": "const"}, "region": {"W": W, "u1_bound": U}}
    report = verify(proof, parse_gain_document(document, proof.schema, proof.id), only={"O14-free", "O15", "O16"})
    o14, o15, o16 = (report.results[k] for k in ("O14-free", "O15", "O16"))
    largest = o15.details.get("largest certified W in [0, 100] (bisection)")
    alpha = o16.value["alpha"] if o16.value else None
    print(f"{str(g1):>5} {str(g2):>5}  {o14.verdict.value:<16} {o15.verdict.value:<10} "
          f"{float(largest) if largest else 0:>10.3f}  {o16.verdict.value:<10} {float(alpha) if alpha else 0:>9.4f}")
