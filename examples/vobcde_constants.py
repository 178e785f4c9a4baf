"""Check paper 002's stated constants (Mm, Cm, Vm) against certified values computed from the
model, and see whether the Theorem's conditions hold under each constant set.

Runs only the constant and condition obligations (no simulation), in a few seconds.
Run: python examples/vobcde_constants.py [GAIN_FILE]
"""

import sys

from lyapcert.core.gainfile import load_gain_file
from lyapcert.registry import gains_dir, get_proof
from lyapcert.engine.runner import verify

proof = get_proof("vobcde")
path = sys.argv[1] if len(sys.argv) > 1 else gains_dir() / "vobcde.paper.toml"
gains = load_gain_file(path, proof.schema, proof.id)
wanted = {"O1", "O5", "O6"} | {f"O{n}-{c}" for n in (26, 27) for c in ("paper", "computed", "computed-tight")}
report = verify(proof, gains, only=wanted)

inertia, coriolis, speed = (report.results[i].value for i in ("O1", "O5", "O6"))
print(f"inf λmin(Mn) = {inertia['Mm']}   (paper Mm = {float(inertia['claimed_Mm']):g}; O1 {report.results['O1'].verdict.value})")
print(f"n²·sup|c_ijk| = {coriolis['n2_sup_cijk']}, tight C* = {coriolis['C_star']}   (paper Cm = {float(coriolis['claimed_Cm']):g})")
print(f"sup‖q̇d‖ = {speed['sup_qdot_d']}   (paper Vm = {float(speed['claimed_Vm']):g}; O6 {report.results['O6'].verdict.value})")
for constants in ("paper", "computed", "computed-tight"):
    c, r = report.results[f"O26-{constants}"], report.results[f"O27-{constants}"]
    print(f"{constants:>15}: conditions 1–2 {c.verdict.value:<9} region (66) {r.verdict.value:<9} {r.message.split(': ', 1)[-1]}")
