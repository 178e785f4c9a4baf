"""Paper 001 (6-DOF parallel force/position control with Euler parameters): conventions, the closed-loop
form ż = F(z)z against the physical 6-DOF model, the environments and the equilibrium structure.

Spec: shared/spec/parallel-force-position.md §2–§3, §6 (pfp-model, O1–O10). O2, O3 and O5 carry one
obligation per reading or environment, named after it.
"""

from lyapcert.core.obligation import Kind, Obligation, Proof, Simulation
from lyapcert.papers.pfp.model_checks import (
    O3_COMBINATIONS, closed_loop_form, consistent_set, environment_model, equilibrium_configuration_check,
    equilibrium_set, equilibrium_uniqueness, linearisation, plant_structure, quaternion_identities, wrench_order,
)
from lyapcert.papers.pfp.setting import pfp_build, pfp_schema
from lyapcert.papers.pfp.sim_checks import e3_equilibria, pfp_simulation_report

PROOF_ID = "pfp-model"

OBLIGATIONS = (
    Obligation("O1", "Sec. 3.1, (8)", "quaternion identities on the unit sphere used by (6)–(10)",
               "ε̃ = Eε̂ + η̂ε̃∞, EᵀE = I − ε̃∞ε̃∞ᵀ, ‖E‖ = 1, R(q1 ⊗ q2) = R(q1)R(q2), …", Kind.PROOF_STEP, "EXACT",
               quaternion_identities),
    Obligation("O2-mf", "Sec. 2, (4)–(5)", "w = (m; f): (5) acts on the wrench in the twist order",
               "u − w = … + (K_F + I)w̃ + K_I∫w̃", Kind.PROOF_STEP, "EXACT", wrench_order("mf")),
    Obligation("O2-fm", "Sec. 2, (4)–(5)", "w = (f; m) as printed in Sec. 2: (5) acts on the wrench consistently",
               "no force gain acts on a moment", Kind.PROOF_STEP, "EXACT", wrench_order("fm")),
    *(Obligation(f"O3-{s}-{h}-{q}", "(6)–(8)", f"ż = F(z)z reproduces the physical loop under s_eta = {s}, "
                 f"H_form = {h}, qsign = {q}", "ż_physical − F(z)z ≡ 0", Kind.PROOF_STEP, "EXACT + SIM",
                 closed_loop_form(s, h, q)) for s, h, q in O3_COMBINATIONS),
    Obligation("O4", "(3)", "Ḋ − 2C is skew-symmetric and Cν is Euler's equation in base coordinates",
               "Ḋ − 2C = −(Ḋ − 2C)ᵀ, Cν = Ḋν", Kind.PROOF_STEP, "EXACT", plant_structure),
    *(Obligation(f"O5-{e}", "Sec. 2", f"{e}: the wrench is the gradient of its potential, ẇ = K(T)ν, K(I − P_K) = K",
                 "dU/dt = wᵀν, ẇ = K(T)ν", Kind.PROOF_STEP, "EXACT", environment_model(e)) for e in ("E1", "E2", "E3")),
    Obligation("O6", "Thm 1 (H1)", "an equilibrium configuration T∞ exists for the data, with η̃∞ > 0",
               "w(T∞) = w_d, K_Pd_T∞ + K_I∫w̃∞ = 0, η̃∞ > 0", Kind.HYPOTHESIS, "EXACT", equilibrium_configuration_check),
    Obligation("O6-unique", "Sec. 4", "T∞ is unique for the data (on M, I_w(0) = 0)", "{T : equilibrium} = {T∞}",
               Kind.HYPOTHESIS, "EXACT", equilibrium_uniqueness),
    Obligation("O7", "(7)–(8)", "the origin is an isolated equilibrium of ż = F(z)z in R²⁴",
               "{z : F(z)z = 0} ∩ B_r = {0}", Kind.PROOF_STEP, "EXACT", equilibrium_set),
    Obligation("O8", "(8)", "no linear combination of z is conserved by ż = F0z (F0 has no kernel)",
               "ker F0ᵀ = {0}", Kind.PROOF_STEP, "EXACT", linearisation),
    Obligation("O9", "§3.6", "M is invariant, B0 spans its tangent space at 0 and 0 is isolated among O7's equilibria "
               "in M", "F0B0 = B0A_r, E ∩ M = isolated points", Kind.PROOF_STEP, "EXACT", consistent_set),
    Obligation("O10", "Sec. 4 (T∞)", "with full-rank E3, 'an equilibrium T∞ exists' picks out a unique point",
               "runs from three ω(0) end at one T∞", Kind.HYPOTHESIS, "EXACT + SIM", e3_equilibria),
)

SCHEMA = pfp_schema(tuple(o.id for o in OBLIGATIONS))

PROOF = Proof(
    id=PROOF_ID,
    share_group="paper-001",  # the runs and exact derivations of one loop are shared
    title="6-DOF parallel force/position control: model, conventions and equilibria",
    paper="Stability analysis of 6-DOF force/position control for robot manipulators (paper 001), Sec. 2–4, (1)–(8)",
    spec="shared/spec/parallel-force-position.md §2–§3, O1–O10",
    schema=SCHEMA,
    build=pfp_build,
    obligations=OBLIGATIONS,
    simulation=Simulation(pfp_simulation_report),
    conclusion="(7)–(8) describe the closed loop (3), (5), (6) with an equilibrium T∞ at z = 0",
)
