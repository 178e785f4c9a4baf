"""Paper 002 (Bouakrif 2016), Sec. 3.1: tracking with measured velocity and a
known robot, controller (16), Lyapunov function (18).

Spec: shared/spec/vobcde.md §4, obligations O8–O10. This module only declares.
"""

from functools import lru_cache

import sympy

from lyapcert.checks.generic import conclusion_from, identity
from lyapcert.core.errors import GainFileError
from lyapcert.core.gainfile import Choice, Matrix, Raw, Scalar, Schema, square_of_size
from lyapcert.models.robot_table import arm_from_model_table, own_arm_fields, own_arm_table
from lyapcert.models.trajectory import trajectory_from_gains
from lyapcert.models.mechanics import (
    PLANAR_TWO_LINK_PLANTS, christoffel_coriolis, generic_manipulator, planar_two_link, two_link_printed_coriolis,
    with_coriolis,
)
from lyapcert.core.obligation import Kind, Obligation, Proof
from lyapcert.papers.vobcde.inertia_premise import inertia_positive_everywhere
from lyapcert.papers.vobcde.known_robot_synthesis import KNOWN_ROBOT_SYNTHESIS
from lyapcert.papers.vobcde.tracking import KnownRobotTracking
from lyapcert.papers.vobcde.theorem_checks import known_robot_limit_premises
from lyapcert.core.results import Verdict
from lyapcert.papers.vobcde.sim_checks import known_robot_simulation
from lyapcert.models.trajectory import paper_two_link_trajectory

PROOF_ID = "vobcde-known-robot"
TEMPLATE = planar_two_link()

SCHEMA = Schema(
    {
        "model": own_arm_fields("paper 002's 2-link arm"),
        "trajectory": {
            "qd": Raw("desired trajectory: one expression in t per joint, e.g. [\"sin(t)\", \"cos(2*t)/2\"] "
                      "(default: paper 002's, for its 2-link arm)", list),
            "period": Scalar("the period of qd [s] (required with qd: the limit argument reads one period)",
                             sign="positive", required=False),
        },
        "gains": {"Kp": Matrix("position gain Kp, diagonal positive definite (n entries or n x n)", None,
                                 diagonal=True, positive_definite=True),
                  "Kv": Matrix("velocity gain Kv, diagonal positive definite (n entries or n x n)", None,
                                 diagonal=True, positive_definite=True)},
        "variants": {
            "coriolis": Choice("Coriolis matrix of the controller and the proof", ("christoffel", "printed"),
                               default="christoffel"),
            "qd1_sign": Choice("sign of the first term of qd1", ("+1", "-1"), default="+1"),
        },
        "simulation": {
            "t_final": Scalar("horizon [s]; the paper does not simulate Sec. 3.1. 15 s lets the slowest mode "
                              "(Re s ≈ −Kv/(2·λmax(Mn)) ≈ −0.8 for the Sec. 4 gains) decay below the tolerance",
                              sign="positive", default=15),
            "error_tolerance": Scalar("envelope tolerance for E and Ė", sign="positive", default="1/1000"),
        },
    },
    obligation_ids=("O8", "O9", "O10", "O10-sim"),
)


@lru_cache(maxsize=None)
def _model(coriolis):
    return with_coriolis(TEMPLATE, two_link_printed_coriolis(TEMPLATE), "printed") if coriolis == "printed" else TEMPLATE


@lru_cache(maxsize=None)
def symbolic_tracking(coriolis):
    """Symbolic masses, lengths, g and diagonal gains (O8, O9)."""
    kp = sympy.diag(*sympy.symbols("kp1 kp2", positive=True))
    kv = sympy.diag(*sympy.symbols("kv1 kv2", positive=True))
    return KnownRobotTracking(_model(coriolis), kp, kv)


def build(gains, tolerances):
    coriolis = gains["variants.coriolis"]
    table = own_arm_table(gains)
    if table is None:
        model = _model(coriolis).with_values(PLANAR_TWO_LINK_PLANTS["nominal"])
        n, symbolic, plant = 2, symbolic_tracking(coriolis), TEMPLATE.with_values(PLANAR_TWO_LINK_PLANTS["nominal"])
        trajectory = trajectory_from_gains(gains, n, lambda: paper_two_link_trajectory(int(gains["variants.qd1_sign"])))
        description = None
    else:
        if coriolis == "printed":
            raise GainFileError(gains.path, "variants.coriolis", "'christoffel' for an arm of your own (the printed "
                                "matrix is paper 002's, for its 2-link arm)", "'printed'")
        arm = arm_from_model_table(table, gains.path)
        model = plant = arm.model
        description = arm.description
        n = model.n
        symbolic = generic_tracking(n)
        trajectory = trajectory_from_gains(gains, n, None)
    return {"tracking": KnownRobotTracking(model, square_of_size(gains, "gains.Kp", n), square_of_size(gains, "gains.Kv", n)),
            "symbolic": symbolic, "plant": plant, "trajectory": trajectory, "own_arm": table is not None,
            "description": description}


@lru_cache(maxsize=None)
def generic_tracking(n):
    """Any n-joint arm with symmetric D and Christoffel C, symbolic diagonal gains (O8, O9 for an arm of your own)."""
    kp = sympy.diag(*sympy.symbols(f"kp1:{n + 1}", positive=True))
    kv = sympy.diag(*sympy.symbols(f"kv1:{n + 1}", positive=True))
    return KnownRobotTracking(generic_manipulator(n), kp, kv)


def _v_dot(k):
    return k.lyapunov_rate() + (k.Edot.T * k.Kv * k.Edot)[0, 0]


def _v_dot_parts(ctx):
    """Paper 002's arm: the symbolic-parameter identity and the gain set's instance. An arm of your own: the identity
    for any arm with symmetric D and Christoffel C, and that the arm's model has that structure exactly."""
    if not ctx.own_arm:
        return {"symbolic": _v_dot(ctx.symbolic), "instance": _v_dot(ctx.tracking)}
    model = ctx.tracking.model
    return {"any n-joint arm with symmetric D and Christoffel C": _v_dot(ctx.symbolic),
            "the arm's D is symmetric": model.D - model.D.T,
            "the arm's C is the Christoffel matrix of its D":
                model.C - christoffel_coriolis(model.D, model.q, model.qdot, simplify=False)}


OBLIGATIONS = (
    Obligation("O8", "(17)", "(17) follows from (16) and (2) with d = 0 (symbolic parameters and gains; for an arm of your own, its exact model with symbolic gains)",
               "Mn Ë + Cn Ė + Kv Ė + Kp E ≡ 0 along the loop", Kind.PROOF_STEP, "EXACT",
               identity(lambda ctx: ctx.symbolic.error_equation_residual(), "(17)")),
    Obligation("O9", "(19)–(20)", "V̇ = −ĖᵀKvĖ along (17) (symbolic parameters, diagonal gains; and the gain-set instance)",
               "V̇ + ĖᵀKvĖ ≡ 0", Kind.PROOF_STEP, "EXACT",
               identity(_v_dot_parts, "V̇ = −ĖᵀKvĖ")),
    Obligation("O10", "Sec. 3.1 conclusion", "E → 0 and Ė → 0: Barbalat gives Ė → 0; the paper's 'from (17), E → 0' "
               "needs lim Ë = 0, supplied here by Barbalat on Ė with bounded E⃛", "Ė → 0, Ë → 0 ⇒ E → 0",
               Kind.CONCLUSION, "LOGIC",
               conclusion_from(("O9",), "Barbalat twice (Ė, then Ë), then (17) with Kp ≻ 0",
                               known_robot_limit_premises(lambda ctx: ctx.tracking, lambda ctx: ctx.trajectory,
                                                          lambda ctx: inertia_positive_everywhere(ctx.tracking.model,
                                                                                                  ctx.description))),
               depends_on=("O9",)),
    Obligation("O10-sim", "Sec. 3.1 conclusion (simulation)", "with the gain set, the physical nominal plant and d = 0, E and Ė "
               "decay (window maxima decrease, last window below tolerance) from rest and from zero",
               "max_window |E|, |Ė| decreasing, last < tolerance", Kind.SIMULATION_CLAIM, "SIM",
               known_robot_simulation(lambda ctx: ctx.tracking, lambda ctx: ctx.trajectory, lambda ctx: ctx.plant),
               required=Verdict.HOLDS_NUMERICALLY),
)

PROOF = Proof(
    id=PROOF_ID,
    title="Tracking with measured velocity, known robot (Sec. 3.1)",
    paper="F. Bouakrif, Trajectory tracking control using velocity observer and disturbances observer for uncertain "
          "robot manipulators without tachometers, Meccanica 2016, Sec. 3.1",
    spec="shared/spec/vobcde.md §4 (O8–O10)",
    schema=SCHEMA,
    build=build,
    obligations=OBLIGATIONS,
    conclusion="E → 0 and Ė → 0",
    synthesis=KNOWN_ROBOT_SYNTHESIS,
)
