"""Paper 000 (Robotic force control by using estimated contact force), Sec. IV:
the McClamroch–Wang reduction (4)–(9) of the example (39)–(42), checked
against the printed (43)–(46) under every OCR reading (spec §3.2, O1–O5).

Spec: shared/spec/estimated-contact-force.md §1–§3, §6 (ecf-transform).
"""


from lyapcert.papers.ecf.schema import ecf_build, ecf_schema
from lyapcert.papers.ecf.sim_checks import ecf_simulation_report
from lyapcert.papers.ecf.transform_checks import (
    constraint_jacobian, euler_lagrange, inertia_regions, output_match, reductions_match,
)
from lyapcert.core.obligation import Kind, Obligation, Proof, Simulation

PROOF_ID = "ecf-transform"




def _o5_part(index):
    def check(ctx):
        cache = ctx.objects.setdefault("_o5", {})
        if "results" not in cache:
            cache["results"] = inertia_regions(ctx)
        return cache["results"][index]
    return check


OBLIGATIONS = (
    Obligation("O1", "(39)–(44)", "for each (constraint, inertia) reading, Q, T, M̄, F̄ and TᵀJᵀ are derived from φ and "
               "(39)–(40), and (4)–(5) solved for (ẍ2, λ) are compared exactly with (43)–(44)",
               "derived − printed ≡ 0 for some reading", Kind.PROOF_STEP, "EXACT", reductions_match),
    Obligation("O2", "(42), (46)", "the output (42) in x equals (46) for a reading accepted by O1",
               "y(Q(x), Tẋ) − (46) ≡ 0", Kind.PROOF_STEP, "EXACT", output_match, depends_on=("O1",)),
    Obligation("O3", "Thm 1 (3), Cond. 1 (3)", "TᵀJᵀ = E1ᵀ whenever φ(Q(x)) ≡ x1 (generic Ω), so E1TᵀJᵀ is "
               "nonsingular at x2 and x̂2 for every reading", "TᵀJᵀ − E1ᵀ ≡ 0", Kind.HYPOTHESIS, "EXACT",
               constraint_jacobian),
    Obligation("O4", "(40)", "for the accepted inertia reading, the velocity terms of (40) are the Euler–Lagrange terms "
               "of ½q̇ᵀM(q)q̇ (potential 50q2², friction q̇2³); information for the reading",
               "M q̈ + F − EL(½q̇ᵀMq̇) − ∇(50q2²) − [0; q̇2³] ≡ 0", Kind.MODEL_CONSTANT, "EXACT", euler_lagrange,
               depends_on=("O1",)),
    Obligation("O5-M", "(1), (40)", "M(q) ≻ 0 on the q2 range the reference visits on [0, horizon]",
               "100 − 4q2² > 0 for q2 ∈ x2d([0, T])", Kind.HYPOTHESIS, "EXACT", _o5_part(0), depends_on=("O1",)),
    Obligation("O5-reduced", "(5), DAE", "E2M̄E2ᵀ ≻ 0 and [[M, −Jᵀ],[J, 0]] is regular for every q",
               "E2M̄E2ᵀ > 0, det ≠ 0", Kind.HYPOTHESIS, "EXACT", _o5_part(1), depends_on=("O1",)),
)

SCHEMA = ecf_schema(tuple(o.id for o in OBLIGATIONS))

PROOF = Proof(
    id=PROOF_ID,
    share_group="paper-000",  # the runs and exact derivations of one loop are shared
    title="Constrained-robot example: McClamroch–Wang reduction against the printed (43)–(46)",
    paper="Robotic force control by using estimated contact force (paper 000), Sec. IV, (39)–(46)",
    spec="shared/spec/estimated-contact-force.md §3, O1–O5",
    schema=SCHEMA,
    build=ecf_build,
    obligations=OBLIGATIONS,
    simulation=Simulation(ecf_simulation_report),
    conclusion="the printed transformed model (43)–(46) follows from (39)–(42) under the accepted reading(s)",
)
