"""Paper 000, Condition 1 and Theorem 3 (separation of observer and computed
torque) with the proof (24)–(38) turned into certified numbers, and the
Sec. IV simulation (O34–O38).

Spec: shared/spec/estimated-contact-force.md §4–§7 (ecf-separation, ecf-sim).
O28 and O31 carry the printed step and its repair as separate obligations.
"""

from lyapcert.papers.ecf.observer_checks import loop_condition
from lyapcert.papers.ecf.schema import ecf_build, ecf_schema
from lyapcert.papers.ecf.synthesis import ECF_SEPARATION_SYNTHESIS
from lyapcert.papers.ecf.separation_checks import (
    annulus, assumption2, cascade, condition1, delta_chain, force_limit, gradient_bounds, input_ball, input_bound,
    input_ball_repair, invariance, lyapunov_v1, nominal_loop, observer_v2, reference_model, uniformity, v1_identity,
)
from lyapcert.papers.ecf.sim_checks import (
    basin, dae_cross_check, ecf_simulation_report, figures_claim, initial_values, sensitivity,
)
from lyapcert.papers.ecf.transform_checks import reductions_match
from lyapcert.core.obligation import Kind, Obligation, Proof, Simulation
from lyapcert.core.results import Verdict

PROOF_ID = "ecf-separation"
SIM = Verdict.HOLDS_NUMERICALLY

OBLIGATIONS = (
    Obligation("O1", "(39)–(44)", "readings of the example that reproduce (43)–(44) (as in ecf-transform)",
               "derived − printed ≡ 0", Kind.PROOF_STEP, "EXACT", reductions_match),
    Obligation("O10", "(48), (49), (51)", "the algebraic loop has one root on the Theorem-3 region",
               "sup|κ| < 1 − 1e-3", Kind.HYPOTHESIS, "EXACT", loop_condition),
    Obligation("O20", "Condition 1", "Gv, Gd > 0, Gf ≥ 0, E1TᵀJᵀ nonsingular, and A_c Hurwitz",
               "Routh(A_c)", Kind.HYPOTHESIS, "EXACT", condition1),
    Obligation("O21", "Assumption 2", "f(t, 0, 0) = 0 and ‖∇x f‖ ≤ α uniformly in t, in tracking coordinates",
               "f(t, e1 = 0, u = 0) = 0", Kind.HYPOTHESIS, "LOGIC + ENCL", assumption2),
    Obligation("O22", "(21)", "with the true states, (21) gives ė1 = A_c e1 and λ ≡ λd (Gf ≠ −1)",
               "ė1 − A_c e1 ≡ 0", Kind.PROOF_STEP, "EXACT", nominal_loop),
    Obligation("O23", "note before (23)", "Ẋd = F̃(Xd) for the reference", "ẍ2d − F̃1(Xd) ≡ 0", Kind.PROOF_STEP,
               "EXACT", reference_model),
    Obligation("O24", "(24)–(25)", "V1 = e1ᵀP1e1 with φ1–φ3 and L", "A_cᵀP1 + P1A_c = −I", Kind.PROOF_STEP, "EXACT",
               lyapunov_v1, depends_on=("O20",)),
    Obligation("O25", "(26)–(27), Thm 3 (2)", "θ1 = sup‖∂h/∂X̂‖ and θ2 = sup‖∂f̄/∂u‖ on the region",
               "certified upper bounds", Kind.HYPOTHESIS, "REGION + ENCL", gradient_bounds),
    Obligation("O26", "Thm 3 (2) uniformly in t", "θ1 and θ2 are bounded uniformly in t", "sup_t θ < ∞",
               Kind.HYPOTHESIS, "ENCL", uniformity),
    Obligation("O27", "(28)–(29)", "V2 from the refined observer certificate on the visited box, ψ1–ψ3",
               "Sym(PoM) ⪯ −2εI", Kind.PROOF_STEP, "LMI", observer_v2),
    Obligation("O28", "(30)", "some δ1 > 0 gives ‖h(X̂, Xd)‖ < ρ for ‖e2‖ < δ1", "‖h(Xd, Xd)‖ < ρ",
               Kind.PROOF_STEP, "LOGIC + ENCL", input_ball),
    Obligation("O28-repair", "(30) repaired", "a ball about the nominal input: δ1 = min(2ρ, ρ/θ1)",
               "θ1‖e2‖ < ρ", Kind.PROOF_STEP, "LOGIC", input_ball_repair, depends_on=("O25",)),
    Obligation("O29", "(31)–(32)", "the δ chain in exact arithmetic (every eps1 × theta reading reported)",
               "δ ≤ δ3/2 < δ2 < ε2 < ε1 ≤ δ1/2", Kind.PROOF_STEP, "EXACT", delta_chain,
               depends_on=("O24", "O25", "O27", "O28-repair")),
    Obligation("O26-U", "O26, O10", "a certified bound on |u1| over the Theorem-3 region, at most the U of the "
               "observer certificate", "sup|r|/(a − sup|β|) ≤ U", Kind.HYPOTHESIS, "REGION + ENCL", input_bound,
               depends_on=("O29",)),
    Obligation("O30", "(33)–(34)", "V̇1 along the loop is ∇V1[f̄(X, h(X̂, Xd)) − g(Xd)] (f23 = plant; printed reported)",
               "f̄(X, u) − plant ≡ 0", Kind.PROOF_STEP, "EXACT + SIM", v1_identity, depends_on=("O24", "O25")),
    Obligation("O31", "(34)–(36)", "V̇1 < 0 for every ‖e1‖ < δ, as printed", "V̇1 < 0 on ‖e1‖ < δ", Kind.PROOF_STEP,
               "EXACT", annulus, depends_on=("O29",)),
    Obligation("O32", "Thm 3 region", "trajectories from ‖e1‖, ‖e‖ < δ stay in the certified region",
               "sublevel-set bounds ≤ region", Kind.PROOF_STEP, "LOGIC + REGION", invariance,
               depends_on=("O10", "O24", "O26-U", "O27", "O29")),
    Obligation("O31-cascade", "(34)–(36) repaired", "e → 0 exponentially and A_c Hurwitz give e1 → 0",
               "cascade", Kind.CONCLUSION, "LOGIC", cascade, depends_on=("O20", "O27", "O29", "O32")),
    Obligation("O33", "(37)–(38)", "(I + Gf)E1TᵀJᵀ(λ − λd) → 0, so λ → λd", "(1 + Gf)(λ − λd) = 2x2(ẍ2 − b)",
               Kind.PROOF_STEP, "EXACT + LOGIC", force_limit),
    Obligation("O35", "Sec. IV initial values", "λ(0) = 4 and λ̂(0) = 3 follow from the printed differential state "
               "under some reading", "algebraic solve at t = 0", Kind.SIMULATION_CLAIM, "EXACT + SIM", initial_values,
               required=SIM),
    Obligation("O36", "Figs. 1–3", "x̂2 → x2 → x2d, v̂ → ẋ2 → ẋ2d, λ̂ → λ → λd on the paper run",
               "per-second error maxima decrease, last < 1e-3", Kind.SIMULATION_CLAIM, "SIM", figures_claim,
               required=SIM),
    Obligation("O37", "DAE", "the DAE in q agrees with the reduced run for every accepted reading",
               "max|q2 − x2| < 1e-6", Kind.SIMULATION_CLAIM, "SIM", dae_cross_check, depends_on=("O1",), required=SIM),
    Obligation("O38", "sensitivity", "sensitivity runs (no expected outcome)", "recorded", Kind.SIMULATION_CLAIM, "SIM",
               sensitivity, required=Verdict.INCONCLUSIVE, slow=True),
    Obligation("O34", "basin", "runs from ‖e1(0)‖ = ‖e(0)‖ = δ/2 converge; larger radii reported",
               "24 directions per radius", Kind.SIMULATION_CLAIM, "SIM", basin, depends_on=("O29",),
               required=Verdict.INCONCLUSIVE, slow=True),
)

SCHEMA = ecf_schema(tuple(o.id for o in OBLIGATIONS))

PROOF = Proof(
    id=PROOF_ID,
    share_group="paper-000",  # the runs and exact derivations of one loop are shared
    title="Separation of observer and computed torque (Theorem 3) with the δ chain made quantitative",
    paper="Robotic force control by using estimated contact force (paper 000), Sec. III Theorem 3, Sec. IV",
    spec="shared/spec/estimated-contact-force.md §4–§7, O20–O38",
    schema=SCHEMA,
    build=ecf_build,
    obligations=OBLIGATIONS,
    synthesis=ECF_SEPARATION_SYNTHESIS,
    simulation=Simulation(ecf_simulation_report),
    conclusion="for ‖X(t0) − Xd(t0)‖ < δ, x2 → x2d, ẋ2 → ẋ2d and λ → λd",
)
