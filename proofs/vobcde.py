"""Paper 002 (Bouakrif 2016), the Theorem of Sec. 3.2: trajectory tracking with a
velocity observer and a disturbance observer (VOBCDE), and the simulation of Sec. 4.

Spec: shared/spec/vobcde.md §5–§9, obligations O1–O7 and O11–O33. Obligations
that depend on a named variant carry it in their id: O18-p26 (update law),
O26-computed (constant set), O2-printed (Coriolis matrix). This module only
declares: model, controller, variants and obligations.
"""

from functools import lru_cache

import sympy

from lyapcert.checks.generic import identity, implication
from lyapcert.core.errors import GainFileError
from lyapcert.core.gainfile import Choice, Matrix, Raw, Scalar, Schema, Vector, square_of_size, vector_of_size
from lyapcert.models.dynamics import MassMatrixLoop
from lyapcert.models.mechanics import (
    PLANAR_TWO_LINK_PLANTS, christoffel_coriolis, generic_manipulator, planar_two_link, two_link_printed_coriolis, with_coriolis,
)
from lyapcert.models.robot_table import arm_from_model_table, own_arm_fields, own_arm_table
from lyapcert.models.trajectory import trajectory_from_gains
from lyapcert.core.obligation import Kind, Obligation, ObligationRegion, Proof, Simulation
from lyapcert.papers.vobcde.tracking import PDOT_READINGS, ObserverGains, ObserverTracking, one_dof_model
from lyapcert.papers.vobcde.hdot_checks import hdot_sign
from lyapcert.papers.vobcde.theorem_checks import (
    assumption1_on_region, condition_margins, implications_52_54, inertia_term_bound, joint_satisfiability,
    linearised_stability, q_bound_claims, q_matrix_positive, realises_43b, region_nonempty, region_radius,
)
from lyapcert.papers.vobcde.constants import (
    CONSTANT_SETS, coriolis_constants, constant_sets_check, gain_scalars, inertia_bounds, trajectory_speed,
)
from lyapcert.papers.vobcde.arm_constants import arm_coriolis_constants, arm_inertia_bounds
from lyapcert.papers.vobcde.synthesis import VOBCDE_SYNTHESIS
from lyapcert.core.results import Result, Verdict
from lyapcert.papers.vobcde.sim_checks import (
    assumption2_along_runs, initial_state_in_region, simulation_claims, simulation_report,
)
from lyapcert.papers.vobcde.simulation import INITIAL_CONDITIONS, LazySimulator
from lyapcert.models.trajectory import paper_two_link_trajectory

PROOF_ID = "vobcde"
CORIOLIS = ("christoffel", "printed")


def _gain(doc):
    return Matrix(f"{doc} (n x n symmetric, or n diagonal entries; n = 2 for the paper's arm)", None)


SCHEMA = Schema(
    {
        "model": own_arm_fields("paper 002's 2-link arm, nominal and true parameters"),
        "trajectory": {
            "qd": Raw("desired trajectory: one expression in t per joint, e.g. [\"sin(t)\", \"cos(2*t)/2\"] "
                      "(required for an arm of your own; default: paper 002's, for its 2-link arm)", list),
            "period": Scalar("the horizon of qd over which Vm is bounded [s] (required with qd)", sign="positive",
                             required=False),
        },
        "gains": {"Kp": _gain("position gain Kp ≻ μ"), "Kv": _gain("velocity gain Kv"), "L": _gain("observer gain L = l·I"),
                  "phi": _gain("disturbance-observer gain φ"), "mu": _gain("gain μ of Q (38)"),
                  "psi": _gain("gain ψ of (43b)/(45)")},
        "constants": {
            "Mm": Scalar("the paper's inertia bound Mm (Property 1)", sign="positive", default=1),
            "Cm": Scalar("the paper's Coriolis bound Cm (Property 3)", sign="positive", default="21/5"),
            "Vm": Scalar("the paper's velocity bound Vm (Assumption 1)", sign="positive", default=10),
            "epsilon": Scalar("margin ε of O14: Q ⪰ εI", sign="positive", default="1/100"),
        },
        "variants": {
            "coriolis": Choice("Coriolis matrix of the controller and the proof", CORIOLIS, default="christoffel"),
            "Tr": Choice("friction at rest T_r (simulation)", ("sat", "zero"), default="sat"),
            "region": Choice("reading of r̄ in (29)/(66)", ("consistent", "literal"), default="consistent"),
            "ic": Choice("initial condition of the verdict runs (all three are simulated)", INITIAL_CONDITIONS,
                         default="matched"),
            "qd1_sign": Choice("sign of the first term of qd1 (OCR cannot show a leading minus)", ("+1", "-1"),
                               default="+1"),
        },
        "simulation": {
            "t_final": Scalar("horizon [s] (Sec. 4: 5 s)", sign="positive", default=5),
            "error_tolerance": Scalar("envelope tolerance of O32(a), in the units of each error", sign="positive",
                                      default="1/1000"),
            "c1": Vector("Coulomb friction c1 [N m] per joint (68; default: the paper's for its arm, none for an "
                         "arm of your own)", None, required=False),
            "c2": Vector("viscous friction c2 [N m s/rad] per joint (69; default as c1)", None, required=False),
            "mu_f": Scalar("friction smoothing velocity μ_f [rad/s] (70)", sign="positive", default="1/100"),
        },
    },
    obligation_ids=(),  # filled below from OBLIGATIONS
)

TEMPLATE = planar_two_link()
PLANTS = {name: dict(values) for name, values in PLANAR_TWO_LINK_PLANTS.items()}


@lru_cache(maxsize=None)
def symbolic_model(coriolis: str):
    if coriolis == "printed":
        return with_coriolis(TEMPLATE, two_link_printed_coriolis(TEMPLATE), "printed")
    return TEMPLATE


def nominal_model(coriolis: str):
    return symbolic_model(coriolis).with_values(PLANTS["nominal"])


#: (68)–(69): the paper's friction, for its 2-link arm
PAPER_FRICTION = {"c1": [sympy.Rational("0.54"), sympy.Rational("0.176")],
                  "c2": [sympy.Rational("0.676"), sympy.Rational("0.88")]}


def _plant(gains):
    """(nominal model, plants, own arm or None): the paper's arm with its nominal and true parameters, or an arm of
    your own, which is its own nominal model and the one plant simulated."""
    table = own_arm_table(gains)
    if table is None:
        return nominal_model(gains["variants.coriolis"]), TEMPLATE, PLANTS, None
    if gains["variants.coriolis"] == "printed":
        raise GainFileError(gains.path, "variants.coriolis", "'christoffel' for an arm of your own (the printed "
                            "matrix is paper 002's, for its 2-link arm)", "'printed'")
    arm = arm_from_model_table(table, gains.path)
    return arm.model, arm.model, {"nominal": {}}, arm


def build(gains, tolerances):
    variants = {k: gains[f"variants.{k}"] for k in ("coriolis", "Tr", "region", "ic", "qd1_sign")}
    model, plant_template, plants, arm = _plant(gains)
    n = model.n
    g = ObserverGains(*(square_of_size(gains, f"gains.{k}", n) for k in ("Kp", "Kv", "L", "phi", "mu", "psi")))
    loops = {r: ObserverTracking(model, g, r) for r in PDOT_READINGS}
    joint = lambda i: ObserverGains(*(sympy.Matrix([[M[i, i]]]) for M in (g.Kp, g.Kv, g.L, g.phi, g.mu, g.psi)))  # noqa: E731
    one_dof = {r: [ObserverTracking(one_dof_model(), joint(i), r) for i in range(n)] for r in PDOT_READINGS}
    trajectory = trajectory_from_gains(gains, n, None if arm else lambda: paper_two_link_trajectory(int(variants["qd1_sign"])))
    friction = {k: list(vector_of_size(gains, f"simulation.{k}", n)) if gains[f"simulation.{k}"] is not None
                else ([sympy.Integer(0)] * n if arm else PAPER_FRICTION[k]) for k in ("c1", "c2")}
    friction["mu_f"] = gains["simulation.mu_f"]
    objects = {
        "model": model, "true_model": None if arm else TEMPLATE.with_values(PLANTS["true"]), "gains_obj": g,
        "loops": loops, "one_dof": one_dof, "trajectory": trajectory, "variants": variants, "plants": plants,
        "gain_scalars": gain_scalars(g), "arm": arm, "own_arm": arm is not None,
        # the loop of the proof-step identities (O11–O13, O16, O21's C terms): the gain set's loop on the paper's arm;
        # for an arm of your own, the same gains on any arm with symmetric D and Christoffel C (O2 checks the arm has
        # that structure), so no arm's D is expanded
        "structural": ObserverTracking(generic_manipulator(n), g, "p45") if arm else loops["p45"],
        "constant_d": tuple((-1) ** i for i in range(n)),
        "simulation_assumptions": {
            "initial conditions": "spec §8 (matched, rest, zero); verdicts use ic = " + variants["ic"],
            "T_r": variants["Tr"], "g": "9.81 m/s² (not stated in the paper)" if arm is None else
            f"{arm.gravity} m/s² in the base frame",
            "integrator": "DOP853 rtol 1e-9, atol 1e-11 (÷√k for k stacked runs), max_step 2e-4; Radau cross-check",
            "controls": "friction off; constant d = (" + ", ".join(str((-1) ** i) for i in range(n)).replace("-", "−")
                        + ") N m",
        },
    }
    objects["simulator"] = LazySimulator(loops["p26"], plant_template, trajectory, friction, variants["Tr"])
    return objects


def loop(reading="p45"):
    return lambda ctx: ctx.loops[reading]


def _rbar_paper(ctx):
    rbar, _ = region_radius(ctx, "paper")
    return rbar.mid if rbar is not None else None


def _form(a, M, b):
    return (a.T * M * b)[0, 0]


def _eq40(o, Fdot, dhat_dot, F, add_subtract=False):
    g, C, v = o.gains, o.coriolis, o.qdot_in_errors
    X = g.mu * Fdot - g.mu * dhat_dot
    head = (-_form(o.ed, g.Kv, o.ed) + _form(o.w, g.Kv, o.w) + _form(o.ed, C(o.vd), o.w) - _form(o.w, o.Mn * g.L, o.w)
            + _form(o.w, C(v), o.ed) - _form(o.w, C(o.w), o.ed) + (o.e.T * X)[0, 0])
    if add_subtract:  # (41)
        return head + (F.T * (X + g.mu * o.ed - o.w))[0, 0] - (o.eps.T * (X + g.mu * o.ed + o.ed - o.w))[0, 0] + (F.T * o.w)[0, 0]
    return head + (F.T * (X + g.mu * o.ed))[0, 0] - (o.eps.T * (X + g.mu * o.ed + o.ed - o.w))[0, 0]


def _hdot_with_free_rates(o):
    """Ḣ along (35)–(36) with F, Ḟ and d̂̇ free (d constant): the setting of (40). (35)–(36) give Mn q̃̈ and Mn Ë,
    so the loop of the errors is in mass-matrix form and Ḣ is taken through H's momentum form, never Mn⁻¹."""
    n = o.n
    F = sympy.Matrix(sympy.symbols(f"F1:{n + 1}", real=True))
    Fdot = sympy.Matrix(sympy.symbols(f"Fdot1:{n + 1}", real=True))
    dhat_dot = sympy.Matrix(sympy.symbols(f"dhatdot1:{n + 1}", real=True))
    y = sympy.Matrix.vstack(o.ed, o.w, o.e, F - o.eps)
    H = (y.T * o.Q * y)[0, 0] / 2
    blocks = (o.e, o.ed, o.w, F, o.eps, o.q)
    states = tuple(s for block in blocks for s in block)
    eye = sympy.eye(n)
    mass = sympy.diag(eye, o.Mn, o.Mn, eye, eye, eye)
    force = sympy.Matrix.vstack(o.ed, o.eq36_rhs(), o.eq35_rhs(), Fdot, dhat_dot, o.qdot_in_errors)
    gradient = lambda block: [sympy.diff(H, s) for s in block]  # noqa: E731
    # ∂H/∂Ė = MnĖ and ∂H/∂q̃̇ = Mn q̃̇ (Q is block diagonal in them): the momentum rows of the inertial blocks
    momentum = gradient(o.e) + list(o.ed) + list(o.w) + gradient(F) + gradient(o.eps) + gradient(o.q)
    errors = MassMatrixLoop("(35)–(36), Ḟ and d̂̇ free", states, mass, force)
    Hdot = errors.derivative(H, momentum)
    return {"(40)": Hdot - _eq40(o, Fdot, dhat_dot, F), "(41) = (40) rearranged":
            _eq40(o, Fdot, dhat_dot, F, True) - _eq40(o, Fdot, dhat_dot, F)}


def _skew_parts(ctx, variant):
    if not ctx.own_arm:
        m = symbolic_model(variant)
        return (lambda S: S + S.T)(m.D_dot - 2 * m.C)
    generic, model = ctx.structural.model, ctx.model
    return {"any n-joint arm with symmetric D and Christoffel C": (lambda S: S + S.T)(generic.D_dot - 2 * generic.C),
            "the arm's D is symmetric": model.D - model.D.T,
            "the arm's C is the Christoffel matrix of its D":
                model.C - christoffel_coriolis(model.D, model.q, model.qdot, simplify=False)}


def _paper_arm_only(check):
    """An obligation about paper 002's own arm (its printed Coriolis matrix or gravity): for an arm of your own it
    does not apply, and says so."""
    def run(ctx):
        if ctx.own_arm:
            return Result(Verdict.INCONCLUSIVE, "LOGIC", "does not apply: the printed Coriolis matrix and gravity are "
                          "paper 002's, for its 2-link arm; an arm of your own has the Christoffel matrix of its D (O2)")
        return check(ctx)
    return run


def _for_the_variant(variant, check):
    """The printed Coriolis variant exists for paper 002's arm only; the Christoffel one for every arm."""
    return _paper_arm_only(check) if variant == "printed" else check


def _own_arm_or(arm_check, claimed_key, paper_check):
    """An arm of your own has its constants from covers (``papers.vobcde.arm_constants``); the paper's arm keeps
    its closed forms."""
    return lambda ctx: arm_check(ctx, ctx.gains[claimed_key]) if ctx.own_arm else paper_check(ctx)


def _coriolis_properties(variant):
    def exprs(ctx):
        m = ctx.structural.model if ctx.own_arm else symbolic_model(variant)
        n = m.n
        x, y, z = (sympy.Matrix(sympy.symbols(f"{s}1:{n + 1}", real=True)) for s in "xyz")
        alpha = sympy.Symbol("alpha", real=True)
        C = lambda v: m.C.xreplace(dict(zip(m.qdot, list(v))))  # noqa: E731
        return {"C(q,x)y = C(q,y)x": C(x) * y - C(y) * x,
                "C(q, z + αx)y = C(q,z)y + αC(q,x)y": C(z + alpha * x) * y - C(z) * y - alpha * C(x) * y}
    return exprs


def _printed_gravity(m):
    m1, m2, l1, l2, g = m.parameters
    q1, q2 = m.q
    return sympy.Matrix([m2 * l2 * g * sympy.cos(q1 + q2) + (m1 + m2) * l1 * g * sympy.cos(q1), m2 * l2 * g * sympy.cos(q1 + q2)])


def _young_48(ctx):
    a, b, Cm, Vm, kappa = sympy.symbols("a b Cm Vm kappa", positive=True)
    c = Cm * (2 * Vm + b)
    rhs = c**2 * a**2 / (2 * kappa) + kappa * b**2 / 2
    return 2 * kappa * (rhs - c * a * b) - (c * a - kappa * b) ** 2


def _young_49_and_50(ctx):
    a, b, e, Cm, Vm, kappa, phimin, phiM, Kvm, psim = sympy.symbols("a b e Cm Vm kappa phimin phiM Kvm psim", positive=True)
    young = 2 * phimin * ((phimin / 2) * a**2 + phiM**2 / (2 * phimin) * b**2 - phiM * a * b) - (phimin * a - phiM * b) ** 2
    c = Cm * (2 * Vm + b)
    collected = (-Kvm * a**2 - kappa * b**2 + c**2 * a**2 / (2 * kappa) + kappa * b**2 / 2 - phimin * a**2 - psim * e**2
                 + phimin * a**2 / 2 + phiM**2 * b**2 / (2 * phimin))
    printed_50 = (-(Kvm - c**2 / (2 * kappa)) * a**2 - (kappa - phiM**2 / phimin) * b**2 / 2 - phimin * a**2 / 2)
    return {"(49) Young gap is a square": young, "(47)+(48)+(49) = (50) − ψm‖E‖²": collected - printed_50 + psim * e**2}


def _delta_identity(ctx):
    Mm, Lm, KvM, phiM, phimin = sympy.symbols("Mm Lm KvM phiM phimin", positive=True)
    delta = (Mm * Lm - KvM - phiM**2 / phimin) / 2
    return 2 * delta - Mm * (Lm - (KvM + phiM**2 / phimin) / Mm)


def _invariance_identity(ctx):
    qm, qM, rbar = sympy.symbols("qm qM rbar", positive=True)
    r0 = sympy.sqrt(qm / qM) * rbar
    return qM * r0**2 - qm * rbar**2  # ½qM r0² = ½qm r̄²: H(0) < ½qm r̄² keeps ‖y‖ < r̄


def _l2_bounds(ctx):
    H0, HT, I_e, I_w, phimin, delta = sympy.symbols("H0 HT I_Edot I_qtildedot phimin delta", positive=True)
    # H(T) − H(0) = ∫Ḣ ≤ −(φmin/2)∫‖Ė‖² − δ∫‖q̃̇‖², H ≥ 0: each integral is bounded as in (58), (64)
    return {"(58)": (2 * (H0 - HT) / phimin) - I_e - (2 / phimin) * (H0 - HT - phimin / 2 * I_e),
            "(64)": (H0 - HT) / delta - I_w - (H0 - HT - delta * I_w) / delta}


def _obligations():
    out = [
        Obligation("O1", "Property 1 (6)", "Mm = inf λmin(Mn), MM = sup λmax(Mn) and the literal inf ‖Mn‖; "
                   "the paper's Mm is a lower bound on λmin(Mn)", "Mm ≤ inf_q λmin(Mn(q))", Kind.MODEL_CONSTANT, "ENCL",
                   _own_arm_or(arm_inertia_bounds, "constants.Mm",
                               inertia_bounds(lambda ctx: ctx.model, lambda ctx: ctx.gains["constants.Mm"],
                                              lambda ctx: {"true": ctx.true_model}))),
    ]
    for v in CORIOLIS:
        out += [
            Obligation(f"O2-{v}", "Property 2 (7)", f"Ṁn − 2Cn is skew-symmetric ({v} Cn, symbolic parameters; for an "
                       "arm of your own, any arm with symmetric D and Christoffel C, and that the arm has that structure)",
                       "(Ṁn − 2Cn) + (Ṁn − 2Cn)ᵀ ≡ 0", Kind.HYPOTHESIS, "EXACT",
                       _for_the_variant(v, identity(lambda ctx, v=v: _skew_parts(ctx, v), f"Ṁn − 2Cn skew ({v})"))),
            Obligation(f"O3-{v}", "Property 4 (9)–(11)", f"C(q,x)y = C(q,y)x and linearity in x ({v} Cn)",
                       "C(q,x)y − C(q,y)x ≡ 0; C(q,z+αx)y − C(q,z)y − αC(q,x)y ≡ 0", Kind.HYPOTHESIS, "EXACT",
                       _for_the_variant(v, identity(_coriolis_properties(v), f"Property 4 ({v})"))),
            Obligation(f"O4-{v}", "(1), (4)–(5), Sec. 4", f"Cn q̇ is the Euler–Lagrange Coriolis vector and Gn the "
                       f"gradient of the potential, as printed ({v} Cn)",
                       "Cn q̇ − (d/dt ∂T/∂q̇ − ∂T/∂q − Mn q̈) ≡ 0; ∇P − G_printed ≡ 0", Kind.HYPOTHESIS, "EXACT",
                       _paper_arm_only(identity(lambda ctx, v=v: {
                           "Coriolis vector": symbolic_model(v).C * sympy.Matrix(TEMPLATE.qdot)
                           - TEMPLATE.euler_lagrange_velocity_terms(),
                           "gravity": TEMPLATE.tau_g - _printed_gravity(TEMPLATE)}, f"Coriolis vector and gravity ({v})"))),
        ]
    out += [
        Obligation("O5", "Property 3 (8)", "sup|c_ijk|, n²·sup|c_ijk|, and the tight C* = sup ‖Cn(q,x)‖₂ over ‖x‖ = 1; "
                   "the paper's Cm bounds C*", "Cm ≥ sup_{q,‖x‖=1} ‖Cn(q,x)‖₂", Kind.MODEL_CONSTANT, "ENCL",
                   _own_arm_or(arm_coriolis_constants, "constants.Cm",
                               coriolis_constants(lambda ctx: ctx.model, lambda ctx: ctx.gains["constants.Cm"]))),
        Obligation("O6", "Assumption 1 (15) in (48), for q̇d", "sup_{t∈[0,5]} ‖q̇d(t)‖₂ ≤ Vm",
                   "sup_t ‖q̇d(t)‖₂ ≤ Vm", Kind.HYPOTHESIS, "ENCL",
                   trajectory_speed(lambda ctx: ctx.trajectory, lambda ctx: ctx.gains["constants.Vm"])),
        Obligation("O7", "constant sets", "paper / computed / computed-tight constant sets as certified brackets",
                   "paper: (Mm, Cm, Vm) stated; computed: O1, n²sup|c_ijk|, max(Vm, O6); tight: Cm = C*",
                   Kind.MODEL_CONSTANT, "ENCL", constant_sets_check(), depends_on=("O1", "O5", "O6")),
        Obligation("O11", "(33)", "(33) follows from (23)–(25)", "ż + Lq̇ − (q̈d + Mn⁻¹KpE + Lq̃̇) ≡ 0",
                   Kind.PROOF_STEP, "EXACT",
                   identity(lambda ctx: (lambda o: o.zdot + o.gains.L * o.qdot - (
                       o.ad + o.u + o.gains.L * (o.qdot - o.qhat_dot)))(ctx.structural),
                       "(33) (u = Mn⁻¹KpE, an unknown solving Mn u = KpE)")),
        Obligation("O12", "(35), (36)", "(35) and (36), with the sign of Ed, follow from (2), (23)–(25) and Property 4",
                   "Mn q̃̈ − (35) ≡ 0; Mn Ë − (36) ≡ 0", Kind.PROOF_STEP, "EXACT",
                   identity(lambda ctx: (lambda o: {
                       "(35)": o.inertia_rate(o.w) - o.eq35_rhs(),
                       "(36)": o.inertia_rate(o.ed) - o.eq36_rhs()})(ctx.structural),
                       "(35)–(36)"), slow=True),
        Obligation("O13", "(37)", "H as printed in (37) equals ½yᵀQy", "H(37) − ½yᵀQy ≡ 0", Kind.PROOF_STEP, "EXACT",
                   identity(lambda ctx: ctx.structural.H_printed - ctx.structural.H, "(37)")),
        Obligation("O14", "(38)–(39)", "Q ≻ 0 with margin: Mn ⪰ Mm I (O1), [[Kp_i, μ_i], [μ_i, μ_i]] ⪰ εI, Kp ≻ μ",
                   "Q ⪰ εI", Kind.HYPOTHESIS, "EXACT", q_matrix_positive(lambda ctx: ctx.gains_obj), depends_on=("O1",)),
        Obligation("O15", "(42), qm and qM", "the exact extreme eigenvalues of Q against qm = min{Mm, Kpm, μm}, "
                   "qM = max{MM, KpM, μM}", "qm ≤ λmin(Q), qM ≥ λmax(Q)", Kind.PROOF_STEP, "EXACT",
                   q_bound_claims(lambda ctx: ctx.gains_obj), depends_on=("O1",)),
        Obligation("O16", "(40), (41)", "Ḣ along (35)–(36) with Ḟ, d̂̇ free and d constant equals (40); (41) is (40) "
                   "rearranged", "Ḣ − (40) ≡ 0; (41) − (40) ≡ 0", Kind.PROOF_STEP, "EXACT",
                   identity(lambda ctx: _hdot_with_free_rates(ctx.structural), "(40)–(41)"), slow=True),
        Obligation("O17", "(43)", "(43a)–(43c) are jointly satisfiable for every (E, Ė, q̃̇), with F = φĖ, X = −ψE",
                   "∃ X, F: (43a) ∧ (43b) ∧ (43c) for all states", Kind.PROOF_STEP, "EXACT",
                   joint_satisfiability(loop())),
    ]
    for r in PDOT_READINGS:
        out.append(Obligation(f"O18-{r}", "(44)–(45) ⇒ (43b)", f"with F = φĖ and ṗ read as {r}, μ(Ḟ − d̂̇) = −ψE "
                              "along the closed loop", "μ(Ḟ − d̂̇) + ψE ≡ 0", Kind.PROOF_STEP, "EXACT",
                              realises_43b(loop(r))))
    for r in PDOT_READINGS:
        out.append(Obligation(f"O19-{r}", "(46)", f"Ḣ derived from the closed-loop vector field (states q, q̇, z, p; d "
                              f"constant; ṗ read as {r}) equals (46); also for the 1-DOF reduction with symbolic gains",
                              "Ḣ_loop − (46) ≡ 0", Kind.PROOF_STEP, "EXACT",
                              identity(lambda ctx, r=r: {
                                  "n = 2 instance": ctx.loops[r].Hdot_along_loop() - ctx.loops[r].eq46(),
                                  "1-DOF, symbolic gains": _one_dof_symbolic(r)}, f"(46) along the loop ({r})",
                                  along=lambda ctx, r=r: ctx.loops[r].implicit)))
    for r in PDOT_READINGS:
        out.append(Obligation(f"O20-{r}", "(46)–(56)", f"Ḣ ≤ 0 on {{‖y‖ < r̄}} along the real closed loop (ṗ read as {r})",
                              "∀y ∈ B: Ḣ ≤ 0", Kind.PROOF_STEP, "EXACT/LDLᵀ (1-DOF), REGION (n = 2)",
                              hdot_sign(r, loop(r), lambda ctx, r=r: ctx.one_dof[r], lambda ctx: ctx.trajectory,
                                        _rbar_paper), depends_on=("O1", "O7", "O15")))
    for c in CONSTANT_SETS:
        out.append(Obligation(f"O21-{c}", "(47) from (46)", f"term-by-term bounds of (47) under the {c} constants",
                              "q̃̇ᵀ(MnL − Kv)q̃̇ ≥ (MmLm − KvM)‖q̃̇‖², ĖᵀφĖ ≥ φmin‖Ė‖², EᵀψE ≥ ψm‖E‖², C terms ≤ ‖T‖‖Ė‖‖q̃̇‖",
                              Kind.PROOF_STEP, "EXACT", inertia_term_bound(loop(), c), depends_on=("O7",)))
    out += [
        Obligation("O22", "(48)", "‖T‖ ≤ Cm(2Vm + ‖q̃̇‖) (Properties 3–4, Assumption 1, O6) and the Young gap is a "
                   "perfect square", "2κ(RHS − LHS) = (Cm(2Vm+b)a − κb)²", Kind.PROOF_STEP, "EXACT, LOGIC",
                   implication(("O5", "O6"), "O22", "Young's inequality with κ = MmLm − KvM > 0",
                               identity(_young_48, "(48) Young gap")), depends_on=("O5", "O6")),
        Obligation("O23", "(49)–(51)", "the Young step for Ėᵀφq̃̇ and the collected bound (50)",
                   "(49) gap is a square; (47)+(48)+(49) ≤ (50)", Kind.PROOF_STEP, "EXACT",
                   identity(_young_49_and_50, "(49)–(51)")),
        Obligation("O24", "(52)–(54)", "(53) is (52) at ‖q̃̇‖ = Vm, (54) ⇔ (53); which of (52) ⇒ (53), "
                   "(53) ∧ ‖q̃̇‖ ≤ Vm ⇒ (52), (65) ⇒ (52) hold", "(52) ⇒ (53)", Kind.PROOF_STEP, "EXACT, LOGIC",
                   implications_52_54()),
        Obligation("O25", "(55)–(56)", "δ > 0 ⇔ condition 2", "2δ = Mm(Lm − (KvM + φM²/φmin)/Mm)", Kind.PROOF_STEP,
                   "EXACT", identity(_delta_identity, "δ > 0 ⇔ condition 2")),
    ]
    for c in CONSTANT_SETS:
        out.append(Obligation(f"O26-{c}", "conditions 1, 2", f"conditions 1 and 2 of the Theorem under the {c} constants",
                              "Lm > ((9/2)(CmVm)²/Kvm + KvM)/Mm;  Lm > (KvM + φM²/φmin)/Mm", Kind.HYPOTHESIS, "EXACT",
                              condition_margins(c), depends_on=("O7",)))
    for c in CONSTANT_SETS:
        out.append(Obligation(f"O27-{c}", "(65)–(66)", f"MmLm − KvM > 0 and r̄ > 0 (B non-empty) under the {c} constants; "
                              "r0 with exact and claimed qm, qM", "κ > 0, r̄ > 0", Kind.HYPOTHESIS, "EXACT",
                              region_nonempty(c), depends_on=("O7", "O15")))
    out += [
        Obligation("O28a", "(66), invariance", "given (42) and Ḣ ≤ 0 on {‖y‖ < r̄}, ‖y(0)‖ < r0 keeps ‖y(t)‖ < r̄",
                   "½qM r0² = ½qm r̄²", Kind.PROOF_STEP, "LOGIC, EXACT",
                   implication(("O20-p45", "O15"), "O28a", "sublevel-set argument with exact qm, qM",
                               identity(_invariance_identity, "qM r0² = qm r̄²")), depends_on=("O20-p45", "O15")),
        Obligation("O28b", "Assumption 1 on B", "does ‖q̇‖ ≤ Vm follow on B (paper constants)?",
                   "y ∈ B ⇒ ‖q̇d − Ė‖ ≤ Vm", Kind.HYPOTHESIS, "LOGIC, EXACT", assumption1_on_region("paper"),
                   depends_on=("O6", "O7", "O15")),
        Obligation("O29", "(57)–(64)", "the L₂ bounds and the limit steps; lim Ë = lim q̃̈ = 0 is not shown in the paper "
                   "and is supplied by Barbalat on Ė, q̃̇ (bounded third derivatives on the bounded invariant set)",
                   "∫‖Ė‖² ≤ 2H(0)/φmin, ∫‖q̃̇‖² ≤ H(0)/δ; Ë, q̃̈ → 0 ⇒ E, Ed → 0", Kind.PROOF_STEP, "LOGIC",
                   implication(("O20-p45", "O14"), "O29", "Barbalat: Ė → 0 and Ë uniformly continuous ⇒ Ë → 0 "
                               "(the paper asserts Ë, q̃̈ → 0 without this step)",
                               identity(_l2_bounds, "(58), (64)")), depends_on=("O20-p45", "O14")),
        Obligation("O30", "Assumption 2 (28)", "ḋ = 0 along the simulated closed loop (lumped d = τ − Mnq̈ − Cnq̇ − Gn)",
                   "sup_t ‖ḋ(t)‖ = 0", Kind.HYPOTHESIS, "SIM", assumption2_along_runs(), slow=True),
    ]
    for c in CONSTANT_SETS:
        out.append(Obligation(f"O31-{c}", "y(0) ∈ B (29)", f"‖y(0)‖ < r0 for the selected initial condition, both plants "
                              f"({c} constants)", "‖y(0)‖ < r0", Kind.HYPOTHESIS, "EXACT arithmetic",
                              initial_state_in_region(c, region_radius), depends_on=("O7", "O15"), slow=True))
    out.append(Obligation("O32", "Sec. 4, Figs. 2–17", "the simulation claims (a)–(e) for each plant, ṗ reading and "
                          "initial condition, friction on", "E, Ė, q̃̇, Ed → 0; ‖q̇‖ ≤ Vm; H non-increasing",
                          Kind.SIMULATION_CLAIM, "SIM", simulation_claims(), required=Verdict.HOLDS_NUMERICALLY, slow=True))
    for r in PDOT_READINGS:
        out.append(Obligation(f"O33-{r}", "linearised 1-DOF loop", f"the 1-DOF closed loop ζ̇ = Aζ (ṗ read as {r}) is "
                              "exponentially stable at m = Mm and m = MM, for the gains of each joint",
                              "Re λ(A(m)) < 0", Kind.CONCLUSION, "EXACT (Routh–Hurwitz)",
                              linearised_stability(r, lambda ctx, r=r: ctx.one_dof[r]), depends_on=("O1",)))
    return tuple(out)


@lru_cache(maxsize=None)
def _one_dof_symbolic(reading):
    o = ObserverTracking(one_dof_model(), ObserverGains.diagonal_symbols(1), reading)
    return o.along_loop(o.Hdot_along_loop() - o.eq46())


OBLIGATIONS = _obligations()
SCHEMA = Schema(SCHEMA.sections, obligation_ids=tuple(o.id for o in OBLIGATIONS))

PROOF = Proof(
    id=PROOF_ID,
    title="Tracking with velocity and disturbance observers (VOBCDE): the Theorem of Sec. 3.2",
    paper="F. Bouakrif, Trajectory tracking control using velocity observer and disturbances observer for uncertain "
          "robot manipulators without tachometers, Meccanica 2016, Sec. 3.2 and Sec. 4",
    spec="shared/spec/vobcde.md §5–§9 (O1–O7, O11–O33)",
    schema=SCHEMA,
    build=build,
    obligations=OBLIGATIONS,
    synthesis=VOBCDE_SYNTHESIS,
    simulation=Simulation(simulation_report),
    # the proof's own reading of ṗ: Ḣ > 0 arbitrarily near y = 0, so the report is "no level", with H's level at
    # the witness as the upper end
    region=ObligationRegion("O20-p45"),
    conclusion="E → 0, Ė → 0, q̃̇ → 0 and Ed → 0 for every y(0) ∈ B (semi-global asymptotic stability)",
)
