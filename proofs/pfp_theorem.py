"""Paper 001, Theorem 1: V of (9)–(10), positivity under (11) and negativity under (12)–(14), the
conclusion, the regional check and the 6-DOF runs (pfp-sim).

Spec: shared/spec/parallel-force-position.md §4, §6 (pfp-theorem, O11–O22; pfp-sim, O25–O26). O12 and
O14 carry one obligation per Λ reading or space; O17's gamma-neg variant, O19's parts and O21's two
questions are separate obligations.
"""

from lyapcert.core.obligation import Kind, Obligation, Proof, Simulation
from lyapcert.papers.pfp.model_checks import consistent_set, equilibrium_configuration_check, equilibrium_set, linearisation
from lyapcert.papers.pfp.negativity import (
    conclusion_M, conclusion_R24, gain_scans, gains_meet_counterparts, local_M, local_R24, obstruction,
    printed_dependence, rate_along_loop, tilt_scan,
)
from lyapcert.papers.pfp.positivity import (
    condition11_implies_P, condition11_satisfiable, direct_positivity, eta_sign, eta_term_identity,
    positivity_all_orientations,
)
from lyapcert.papers.pfp.region_check import region_check
from lyapcert.papers.pfp.setting import pfp_build, pfp_schema
from lyapcert.papers.pfp.sim_checks import convergence, pfp_simulation_report, scan_convergence
from lyapcert.papers.pfp.synthesis import PFP_THEOREM_SYNTHESIS
from lyapcert.core.results import Verdict

PROOF_ID = "pfp-theorem"
SIM = Verdict.HOLDS_NUMERICALLY

OBLIGATIONS = (
    Obligation("O6", "Thm 1 (H1)", "an equilibrium configuration T∞ exists with η̃∞ > 0 (as in pfp-model)",
               "w(T∞) = w_d, η̃∞ > 0", Kind.HYPOTHESIS, "EXACT", equilibrium_configuration_check),
    Obligation("O7", "(7)–(8)", "the origin is an isolated equilibrium of ż = F(z)z (as in pfp-model)",
               "{z : F(z)z = 0} ∩ B_r = {0}", Kind.PROOF_STEP, "EXACT", equilibrium_set),
    Obligation("O8", "(8)", "no linear combination of z is conserved (as in pfp-model)", "ker F0ᵀ = {0}",
               Kind.PROOF_STEP, "EXACT", linearisation),
    Obligation("O9", "§3.6", "M is invariant and F0B0 = B0A_r (as in pfp-model)", "F0B0 = B0A_r", Kind.PROOF_STEP,
               "EXACT", consistent_set),
    Obligation("O11", "(9)", "the ε̂-block and the η̂ term of V combine to 2c(1 − η̂)",
               "c|ε̂|² + c(η̂ − 1)² = 2c(1 − η̂)", Kind.PROOF_STEP, "EXACT", eta_term_identity),
    Obligation("O11-sign", "(9)", "V is a function of the physical state (q̂ and −q̂ give the same V)",
               "V(q̂) = V(−q̂)", Kind.PROOF_STEP, "EXACT", eta_sign),
    Obligation("O12-printed", "(11) ⇒ C1", "with Λ = blockdiag(ρI, βI), (11) implies P ≻ 0",
               "(11) ⇒ P ≻ 0 ∀D ⪯ λ_MI", Kind.PROOF_STEP, "EXACT + SIM", condition11_implies_P("printed")),
    Obligation("O12-swap", "(11) ⇒ C1", "with Λ = blockdiag(βI, ρI), (11) implies P ≻ 0",
               "(11) ⇒ P ≻ 0 ∀D ⪯ λ_MI", Kind.PROOF_STEP, "EXACT + SIM", condition11_implies_P("swap")),
    Obligation("O13", "(11)", "some Π = (β, γ, δ, ρ) > 0 satisfies (11) for the body and gains",
               "∃Π > 0: (11)", Kind.HYPOTHESIS, "EXACT", condition11_satisfiable),
    Obligation("O14", "(9)–(10)", "P ≻ 0 in R²⁴ for the gain set's Π", "P ≻ 0", Kind.HYPOTHESIS, "EXACT",
               direct_positivity("R24")),
    Obligation("O14-SO3", "(9)–(10), C1", "P(D(R)) ≻ 0 for every orientation R (V positive definite in z wherever "
               "the end effector points)", "P(D(R)) ≻ 0 ∀R ∈ SO(3)", Kind.HYPOTHESIS, "LOGIC / REGION",
               positivity_all_orientations, depends_on=("O12-printed",)),
    Obligation("O14-M", "(9)–(10)", "B0ᵀPB0 ≻ 0 on M for the gain set's Π", "B0ᵀPB0 ≻ 0", Kind.HYPOTHESIS, "EXACT",
               direct_positivity("M")),
    Obligation("O15", "V̇, [5]", "V̇ = zᵀPż + ½zᵀṖz + 2c(η̂ − 1)η̂̇ along the physical loop matches finite differences",
               "|V̇ − ΔV/Δt| ≤ 1e-6·|V̇|", Kind.PROOF_STEP, "SIM", rate_along_loop, required=SIM),
    Obligation("O16", "C2, R²⁴", "some P of (10) gives Sym(PF0) ≺ 0 in R²⁴ (γ gridded; every Λ, with and without "
               "(11), gamma-neg)", "max t: P ⪰ εI, Sym(PF0) ⪯ −tI, t > 0", Kind.PROOF_STEP, "EXACT + LMI", local_R24),
    Obligation("O17", "C2 on M", "some P of (10) with γ > 0 gives B0ᵀSym(PF0)B0 ≺ 0 on M",
               "max t: P ⪰ εI, B0ᵀSym(PF0)B0 ⪯ −tI, t > 0", Kind.PROOF_STEP, "EXACT + LMI", local_M),
    Obligation("O17-gamma-neg", "C2 on M", "gamma-neg: some P of (10) with γ < 0 gives B0ᵀSym(PF0)B0 ≺ 0 on M",
               "max t over the γ < 0 grid", Kind.PROOF_STEP, "LMI", lambda ctx: local_M(ctx, -1),
               required=Verdict.INCONCLUSIVE),
    Obligation("O18", "C2, (12)–(14)", "(12)–(14) can make −V̇ positive definite with the P of (10) (exact "
               "obstruction search on the one-dimensional contact reductions)", "some principal minor of "
               "−B0ᵀSym(PF0)B0 has a fixed sign", Kind.PROOF_STEP, "EXACT", obstruction),
    Obligation("O19-dependence", "(12)–(14)", "the conditions depend only on the printed arguments "
               "(c1; c̲2, c̄2 of (K_P, K_F); c3 of (K_P, K_F, K_I, K))", "Routh–Hurwitz of the reductions",
               Kind.PROOF_STEP, "EXACT", printed_dependence),
    Obligation("O19-gains", "(12)–(14) made concrete", "the gains meet the Routh–Hurwitz counterparts of (12)–(14): "
               "A_r is Hurwitz", "Routh array of det(sI − A_r)", Kind.HYPOTHESIS, "EXACT", gains_meet_counterparts),
    Obligation("O19-scan", "(12)–(14)", "scans of k_IP, k_DP, k_IR: the Hurwitz boundary of A_r matches the "
               "reductions' Routh–Hurwitz bounds", "scan bracket ∋ bound", Kind.SIMULATION_CLAIM, "EXACT + LMI",
               gain_scans, required=Verdict.INCONCLUSIVE),
    Obligation("O20", "Thm 1 (H1)", "tilt scan of R_d: A_r stays Hurwitz as η̃∞ → 0", "max Re eig(A_r) < 0 on the scan",
               Kind.SIMULATION_CLAIM, "EXACT + LMI", tilt_scan, required=Verdict.INCONCLUSIVE),
    Obligation("O21-R24", "Thm 1", "the origin of ż = F(z)z is asymptotically stable in R²⁴",
               "0 is AS for ż = F(z)z", Kind.CONCLUSION, "LOGIC", conclusion_R24, depends_on=("O7", "O8")),
    Obligation("O21-M", "Thm 1 on M", "T∞ is asymptotically stable relative to M", "A_r Hurwitz and M invariant",
               Kind.CONCLUSION, "LOGIC + EXACT", conclusion_M, depends_on=("O9", "O19-gains")),
    Obligation("O22", "C1–C2 on box ∩ M", "V > 0 and V̇ < 0 on the gain set's box ∩ M for the printed P with the "
               "gain set's Π", "V̇ < 0 at every sampled state", Kind.PROOF_STEP, "REGION",
               lambda ctx: region_check(ctx, ctx.setting.params, "printed P (gain set's Π)"),
               required=Verdict.INCONCLUSIVE),
    Obligation("O25", "Thm 1 (pfp-sim)", "6-DOF runs from the spec's initial conditions converge: q → q∞, p → p∞, "
               "w → w_d", "|z(T)| ≤ max(1e-3, exp(α_rT/2))·|z(0)|, α_r = max Re eig A_r", Kind.SIMULATION_CLAIM, "SIM", convergence, required=SIM),
    Obligation("O26", "(12)–(14), (H1) (pfp-sim)", "the O19/O20 scan runs decay exactly where A_r is Hurwitz",
               "sign of max Re eig(A_r) = decay of |z|", Kind.SIMULATION_CLAIM, "SIM", scan_convergence,
               required=Verdict.INCONCLUSIVE),
)

SCHEMA = pfp_schema(tuple(o.id for o in OBLIGATIONS))

PROOF = Proof(
    id=PROOF_ID,
    share_group="paper-001",  # the runs and exact derivations of one loop are shared
    title="6-DOF parallel force/position control: Theorem 1",
    paper="Stability analysis of 6-DOF force/position control for robot manipulators (paper 001), Sec. 5, "
          "Theorem 1, (9)–(14)",
    spec="shared/spec/parallel-force-position.md §4, O11–O22, O25–O26",
    schema=SCHEMA,
    build=pfp_build,
    obligations=OBLIGATIONS,
    synthesis=PFP_THEOREM_SYNTHESIS,
    simulation=Simulation(pfp_simulation_report),
    conclusion="some constant gains make the origin of ż = F(z)z asymptotically stable",
)
