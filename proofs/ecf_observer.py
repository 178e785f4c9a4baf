"""Paper 000, Theorem 1 (the observer (10)–(12), from the authors' earlier work)
for the Sec. IV example (47)–(50), with the controller (51)–(52).

Spec: shared/spec/estimated-contact-force.md §4, §6 (ecf-observer, O6–O19);
O10 is split into its region part and its along-the-run part, O16 gains its region over the parameters
(O16-region, O16-region-runs), O14 into the
structured and free P of Assumption 1, O8 into the two readings of (52).
"""

from lyapcert.papers.ecf.observer_checks import (
    assumption_1_1, assumption_1_2, condition2_box, condition2_global, controller_rows, decay_rate,
    error_factorisation, force_estimate, loop_condition, observer_instance, output_map, refined_certificate,
    u1_cancellation,
)
from lyapcert.papers.ecf.parameter_region import parameter_region, parameter_region_runs
from lyapcert.papers.ecf.schema import ecf_build, ecf_schema
from lyapcert.papers.ecf.synthesis import ECF_OBSERVER_SYNTHESIS
from lyapcert.papers.ecf.sim_checks import a_posteriori, ecf_simulation_report, loop_along_runs
from lyapcert.papers.ecf.transform_checks import reductions_match
from lyapcert.core.obligation import Kind, Obligation, ObligationRegion, Proof, Simulation
from lyapcert.core.results import Verdict

PROOF_ID = "ecf-observer"

OBLIGATIONS = (
    Obligation("O1", "(39)–(44)", "readings of the example that reproduce (43)–(44) (as in ecf-transform)",
               "derived − printed ≡ 0", Kind.PROOF_STEP, "EXACT", reductions_match),
    Obligation("O6", "(47)", "C̄ = [2 2] on [ẋ2; x2] and C̄e = 2s", "[0 2]y = 2x2 + 2ẋ2", Kind.PROOF_STEP, "EXACT",
               output_map),
    Obligation("O7", "(10)–(12) vs (48)–(50)", "the example's observer (48)–(50) is (10)–(12) instantiated, under "
               "each inj12 reading", "derived − printed ≡ 0 row by row", Kind.PROOF_STEP, "EXACT", observer_instance,
               depends_on=("O1",)),
    Obligation("O8-printed", "(51)–(52), (22)", "(51)–(52) with 0.001v̂³ equal (22) solved for u",
               "u(22) − (51)–(52) ≡ 0", Kind.PROOF_STEP, "EXACT", controller_rows("printed"), depends_on=("O1",)),
    Obligation("O8-matched", "(51)–(52), (22)", "(51)–(52) with 0.01v̂³ equal (22) solved for u",
               "u(22) − (51)–(52) ≡ 0", Kind.PROOF_STEP, "EXACT", controller_rows("matched"), depends_on=("O1",)),
    Obligation("O9", "(44), (49), (51)–(52)", "under (51)–(52), u1 cancels from d/dt v̂ and from ẍ2",
               "∂(d/dt v̂)/∂u1 = ∂(d/dt v̂)/∂|u1| = ∂ẍ2/∂u1 = 0", Kind.PROOF_STEP, "EXACT", u1_cancellation),
    Obligation("O10", "(48), (49), (51)", "the algebraic loop a·u1 − β|u1| = r has exactly one root on the Theorem-3 "
               "region: |κ| = |β/a| < 1 − 1e-3", "sup|8GfH x̂2 s/(1 + Gf)| < 1 − 1e-3", Kind.HYPOTHESIS, "EXACT",
               loop_condition),
    Obligation("O10-sim", "(48), (49), (51)", "the loop stays uniquely solvable along the paper run",
               "|κ(t)| < 1 − 1e-3", Kind.SIMULATION_CLAIM, "SIM", loop_along_runs, required=Verdict.HOLDS_NUMERICALLY),
    Obligation("O11", "Assumption 1(1)", "P2C̄ᵀC̄ = 0 restricts P, and R_i exist for every admissible P",
               "[(E2M̄E2ᵀ)⁻¹E2Tᵀ; 0]u = P⁻¹C̄ᵀΣR_iu_i", Kind.HYPOTHESIS, "EXACT", assumption_1_1),
    Obligation("O12", "Assumption 1(2)", "∇R_i = L_iC̄ with ‖L_i‖ ≤ H_i for some admissible P",
               "∇R_i − L_iC̄ ≡ 0", Kind.HYPOTHESIS, "EXACT", assumption_1_2),
    Obligation("O13", "(44), (49), (50)", "the error dynamics are ė = M(w̄, u1, |u1|)e, affine in (w̄, u1, |u1|), "
               "w̄ ∈ [0, max(ẋ2², v̂²)], free of u2", "ė − M e ≡ 0", Kind.PROOF_STEP, "EXACT", error_factorisation),
    Obligation("O14-structured", "Thm 1 (2)", "condition (2) for all (x2, ẋ2) ∈ R² with P as in Assumption 1 "
               "(P2C̄ᵀC̄ = 0); all four gain_sign readings reported", "Sym(PA(X)) ⪯ −2εI ∀X", Kind.HYPOTHESIS,
               "EXACT + LMI", condition2_global("structured")),
    Obligation("O14-free", "Thm 1 (2)", "condition (2) for all (x2, ẋ2) ∈ R² with any P ≻ 0",
               "Sym(PA(X)) ⪯ −2εI ∀X", Kind.HYPOTHESIS, "EXACT + LMI", condition2_global("free")),
    Obligation("O15", "Thm 1 (2), box(W)", "condition (2) on |ẋ2| ≤ W (vertex LMIs), maximal decay, largest W",
               "Sym(PA(w)) ⪯ −2εI, w ∈ {0, W²}", Kind.HYPOTHESIS, "LMI", condition2_box),
    Obligation("O16", "refined (O13)", "a common quadratic certificate for the exact error dynamics on w̄ ≤ W², "
               "|u1| ≤ U", "Sym(PM(w̄, u1)) ⪯ −2εI at the vertices", Kind.PROOF_STEP, "LMI", refined_certificate),
    Obligation("O16-region", "refined (O13), region", "the largest box B(s) = {w̄ ≤ (sW)², |u1| ≤ sU} with a common "
               "quadratic certificate, s bracketed: exact P at s_lo, exact Farkas certificate at s_hi",
               "Sym(PM) ≺ 0 on B(s_lo); no P on B(s_hi)", Kind.PROOF_STEP, "LMI", parameter_region,
               required=Verdict.INCONCLUSIVE),
    Obligation("O16-region-runs", "refined (O13), region", "the error dynamics under random piecewise-constant "
               "parameters in B(0.9·s_lo) converge (12 runs; 12 in B(3·s_hi) reported)", "eᵀPe(T) ≤ 10⁻³·eᵀPe(0)",
               Kind.SIMULATION_CLAIM, "SIM", parameter_region_runs, depends_on=("O16-region",),
               required=Verdict.INCONCLUSIVE),
    Obligation("O17", "(13), (14)", "eᵀPe ≤ e0ᵀPe0·exp(−η(t − t0)) with η = 2ε/λmax(P), from O16",
               "V̇ ≤ −α*V", Kind.CONCLUSION, "LMI + LOGIC", decay_rate, depends_on=("O16",)),
    Obligation("O18", "Thm 1: λ̂ → λ", "λ̂ − λ in terms of e, ė and the states; what e → 0 alone does not give",
               "λ̂ − λ = −2e_v(ẋ2 + v̂) − 2e_x ẍ2 − 2x̂2ė_v − 2x̂2G3o s", Kind.PROOF_STEP, "EXACT + LOGIC",
               force_estimate),
    Obligation("O19", "a posteriori", "a refined certificate on the box the paper run visits on [t*, T]",
               "earliest t* with a certificate", Kind.SIMULATION_CLAIM, "LMI + SIM", a_posteriori,
               required=Verdict.HOLDS_NUMERICALLY),
)

SCHEMA = ecf_schema(tuple(o.id for o in OBLIGATIONS))

PROOF = Proof(
    id=PROOF_ID,
    share_group="paper-000",  # the runs and exact derivations of one loop are shared
    title="Constrained-robot observer (Theorem 1) for the Sec. IV example",
    paper="Robotic force control by using estimated contact force (paper 000), Sec. II Theorem 1 and Sec. IV (47)–(52)",
    spec="shared/spec/estimated-contact-force.md §4, O6–O19",
    schema=SCHEMA,
    build=ecf_build,
    obligations=OBLIGATIONS,
    synthesis=ECF_OBSERVER_SYNTHESIS,
    simulation=Simulation(ecf_simulation_report),
    region=ObligationRegion("O16-region", runs="O16-region-runs"),
    conclusion="the observer (48)–(50) is an asymptotic observer: (13) and λ̂ → λ",
)
