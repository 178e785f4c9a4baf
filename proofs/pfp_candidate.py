"""Paper 001, the spec's candidate variant of Theorem 1 (§5): P_c with separate Δ, Λ and Γ < 0, checked on M.

Spec: shared/spec/parallel-force-position.md §5, §6 (pfp-candidate, O23–O24), with O9 (M), the regional
check O22 and the runs O25 for the candidate's certificate.
"""

from lyapcert.core.obligation import Kind, Obligation, ObligationRegion, Proof, Simulation
from lyapcert.papers.pfp.candidate import (
    candidate_logic, candidate_region, candidate_sdp, candidate_sublevel, certificate_params,
    candidate_sublevel_runs,
)
from lyapcert.papers.pfp.model_checks import consistent_set
from lyapcert.papers.pfp.negativity import gains_meet_counterparts
from lyapcert.papers.pfp.setting import pfp_build, pfp_schema
from lyapcert.papers.pfp.sim_checks import certificate_along_runs, convergence, pfp_simulation_report
from lyapcert.papers.pfp.synthesis import PFP_CANDIDATE_SYNTHESIS
from lyapcert.core.results import Verdict

PROOF_ID = "pfp-candidate"
SIM = Verdict.HOLDS_NUMERICALLY


def _certificate(ctx):
    return certificate_params(ctx)[0]


def _report(ctx):
    params = _certificate(ctx)
    return pfp_simulation_report(ctx, None if params is None else ("V_c (O23 certificate)", params))


OBLIGATIONS = (
    Obligation("O9", "§3.6", "M is invariant, F0B0 = B0A_r and 0 is isolated in M (as in pfp-model)",
               "F0B0 = B0A_r", Kind.PROOF_STEP, "EXACT", consistent_set),
    Obligation("O19-gains", "A_r", "A_r is Hurwitz (exact Routh; as in pfp-theorem)", "Routh array",
               Kind.HYPOTHESIS, "EXACT", gains_meet_counterparts),
    Obligation("O23", "§5", "the candidate SDP on M has a certificate on the (γ_R, γ_P) grid",
               "B0ᵀP_cB0 ⪰ 1e-3I, B0ᵀSym(P_cF0)B0 ⪯ −tI, t > 0", Kind.HYPOTHESIS, "LMI", candidate_sdp),
    Obligation("O24", "§5", "O9, O23 and the η̂ term give local asymptotic stability of T∞ relative to M",
               "certificate ⇒ LAS on M, consistent with A_r", Kind.CONCLUSION, "LOGIC", candidate_logic,
               depends_on=("O9", "O23")),
    Obligation("O22", "§5 on box ∩ M", "V_c > 0 and V̇_c < 0 on the gain set's box ∩ M (the O23 certificate)",
               "V̇_c < 0 at every sampled state", Kind.PROOF_STEP, "REGION", candidate_region,
               required=Verdict.INCONCLUSIVE),
    Obligation("O22-sublevel", "§5 on M", "a sublevel set {V_c < c} ∩ M around T∞ on which V_c > 0 and V̇_c < 0 "
               "(the O23 certificate), certified: a region of attraction relative to M", "V̇_c = yᵀG(ω, ε̂)y, "
               "G ≺ 0 on W, V_c ≥ c on ∂W", Kind.PROOF_STEP, "REGION", candidate_sublevel, depends_on=("O9", "O23"),
               required=Verdict.INCONCLUSIVE),
    Obligation("O22-sublevel-runs", "§5 on M (pfp-sim)", "runs of the physical loop started inside the certified "
               "level converge (12 at 0.9·c in W; 12 at 3·c, reported)", "V_c(T) ≤ V_c(0)/10", Kind.SIMULATION_CLAIM,
               "SIM", candidate_sublevel_runs, depends_on=("O22-sublevel",), required=Verdict.INCONCLUSIVE),
    Obligation("O25", "pfp-sim", "6-DOF runs converge (as in pfp-theorem)", "|z(T)| ≤ max(1e-3, exp(α_rT/2))·|z(0)|, α_r = max Re eig A_r",
               Kind.SIMULATION_CLAIM, "SIM", convergence, required=SIM),
    Obligation("O25-certificate", "pfp-sim", "V̇_c < 0 along the main and small runs", "V̇_c(t) < 0",
               Kind.SIMULATION_CLAIM, "SIM", certificate_along_runs(_certificate, "the O23 certificate"),
               required=Verdict.INCONCLUSIVE),
)

SCHEMA = pfp_schema(tuple(o.id for o in OBLIGATIONS))

PROOF = Proof(
    id=PROOF_ID,
    share_group="paper-001",  # the runs and exact derivations of one loop are shared
    title="6-DOF parallel force/position control: the candidate variant on M",
    paper="Stability analysis of 6-DOF force/position control for robot manipulators (paper 001); candidate variant "
          "of Theorem 1 (spec §5, not in the paper)",
    spec="shared/spec/parallel-force-position.md §5, O23–O24",
    schema=SCHEMA,
    build=pfp_build,
    obligations=OBLIGATIONS,
    synthesis=PFP_CANDIDATE_SYNTHESIS,
    simulation=Simulation(_report),
    region=ObligationRegion("O22-sublevel", runs="O22-sublevel-runs"),
    conclusion="T∞ is locally asymptotically stable relative to M, with V_c as certificate",
)
