"""For paper 001's 6-DOF parallel force/position controller: is T∞ stable relative to the physically
consistent states M for your gains (exact Routh of A_r), does the printed P of (10) admit (11), and does the
spec's candidate P_c give an exact certificate (O23), and how large a sublevel set of V_c on M is then certified
to lie in the region of attraction (O22-sublevel)? The body, contact (E2) and desired values are the spec's
suggested settings.

Run: python examples/pfp_candidate_certificate.py [k_DR k_DP k_PR k_PP k_FR k_FP k_IR k_IP] [grid]
"""

import sys

from lyapcert.core.gainfile import parse_gain_document
from lyapcert.registry import get_proof
from lyapcert.engine.runner import verify

NAMES = ("k_DR", "k_DP", "k_PR", "k_PP", "k_FR", "k_FP", "k_IR", "k_IP")
G_A = (2, 40, 8, 100, "1/2", "1/2", 2, 5)
values = sys.argv[1:9] if len(sys.argv) >= 9 else G_A
grid = sys.argv[9] if len(sys.argv) > 9 else 3

gains = dict(zip(NAMES, values))
print("gains:", ", ".join(f"{k} = {v}" for k, v in gains.items()), f"(candidate grid {grid}×{grid})")
theorem, candidate = get_proof("pfp-theorem"), get_proof("pfp-candidate")
document = {"name": "example", "gains": gains, "candidate": {"grid": grid}}
report = verify(theorem, parse_gain_document({**document, "proof": theorem.id}, theorem.schema, theorem.id),
                only={"O13", "O19-gains"})
for oid in ("O13", "O19-gains"):
    result = report.results[oid]
    print(f"  {oid:<12} {result.verdict.value:<18} {result.message}")
report = verify(candidate, parse_gain_document({**document, "proof": candidate.id}, candidate.schema, candidate.id),
                only={"O9", "O19-gains", "O23", "O24", "O22-sublevel"})
for oid in ("O23", "O24", "O22-sublevel"):
    result = report.results[oid]
    print(f"  {oid:<12} {result.verdict.value:<18} {result.message}")
