"""Certified constants (Mm, MM, γ) of six- and seven-joint arms from example-robot-data, each model first held to
Pinocchio's (M, g and ∂g/∂q at seeded configurations), then its brackets and seconds.

    python benchmarks/seven_joint_arms.py                  # the Panda (fingers locked) and the xArm7, gap 1e-6
    python benchmarks/seven_joint_arms.py --arm panda --gap 1e-4

Needs the test extras (example-robot-data, pin). Each line gives the seconds to build the model, the largest
relative differences from Pinocchio, then per constant its bracket, its relative width, whether it closed to the
gap, how its outer end was proved and its seconds; a bracket left open says why.
"""

from __future__ import annotations

import argparse
import time
from importlib import metadata

import numpy as np

#: name -> (URDF under example-robot-data's robots/, joints locked at 0)
ARMS = {
    "panda": ("panda_description/urdf/panda.urdf", ("panda_finger_joint1", "panda_finger_joint2")),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", ()),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", ()),
}


def robots_directory():
    return metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")


def pinocchio_differences(arm, urdf: str, locked: tuple, samples: int = 20) -> dict:
    """The largest relative differences between lyapcert's M, g = τg and ∂g/∂q and Pinocchio's, at seeded
    configurations of the arm's domain."""
    import pinocchio as pin

    from lyapcert.certify.interval import compile_float

    full = pin.buildModelFromUrdf(urdf)
    reduced = pin.buildReducedModel(full, [full.getJointId(j) for j in locked], pin.neutral(full)) if locked else full
    data = reduced.createData()
    names = [reduced.names[i] for i in range(1, reduced.njoints)]
    order = [names.index(j) for j in arm.description.dof]
    model = arm.model
    n = model.n
    M = compile_float(list(model.D), list(model.q))
    g = compile_float(list(model.tau_g), list(model.q))
    dg = compile_float(list(model.gravity_jacobian), list(model.q))
    lo, hi = (np.asarray(b, float) for b in arm.domain.float_bounds)
    worst = {"M": 0.0, "g": 0.0, "dg/dq": 0.0}
    for q in lo + (hi - lo) * np.random.default_rng(0).random((samples, n)):
        x = np.zeros(reduced.nq)
        x[order] = q
        theirs = {"M": pin.crba(reduced, data, x), "g": pin.computeGeneralizedGravity(reduced, data, x),
                  "dg/dq": pin.computeGeneralizedGravityDerivatives(reduced, data, x)}
        mine = {"M": np.array([float(np.asarray(v)) for v in M(*q)]).reshape(n, n),
                "g": np.array([float(np.asarray(v)) for v in g(*q)]),
                "dg/dq": np.array([float(np.asarray(v)) for v in dg(*q)]).reshape(n, n)}
        upper = np.triu(np.asarray(theirs["M"]))  # crba fills the upper triangle only
        theirs["M"] = upper + upper.T - np.diag(np.diag(upper))
        for key in worst:
            other = np.asarray(theirs[key])
            other = other[np.ix_(order, order)] if other.ndim == 2 else other[order]
            worst[key] = max(worst[key], float(np.abs(mine[key] - other).max() / max(np.abs(other).max(), 1e-300)))
    return worst


def _end(value, infinite: str) -> str:
    return infinite if value is None else f"{value:.10g}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arm", action="append", choices=sorted(ARMS), help="arms (default: panda and xarm7)")
    parser.add_argument("--gap", type=float, default=1e-6, help="relative gap of each bracket (default 1e-6)")
    args = parser.parse_args()

    from lyapcert.checks.arm_constants import arm_constants
    from lyapcert.models.robot_table import arm_from_model_table

    for name in args.arm or ["panda", "xarm7"]:
        relative, locked = ARMS[name]
        urdf = str(robots_directory() / relative)
        started = time.perf_counter()
        table = {"urdf": urdf} | ({"lock": {j: 0 for j in locked}} if locked else {})
        arm = arm_from_model_table(table, "<benchmark>")
        built = time.perf_counter() - started
        print(f"{name}: {arm.model.n} joints, model built in {built:.1f} s", flush=True)
        differences = pinocchio_differences(arm, urdf, locked)
        print("  against Pinocchio (largest relative difference at 20 seeded configurations): "
              + ", ".join(f"{k} {v:.1e}" for k, v in differences.items()), flush=True)
        for c in arm_constants(arm, relative_gap=args.gap):
            how = "joint-by-joint" if c.method == "chain" else f"{c.cells} cells"
            width = "—" if c.relative_width is None else f"{c.relative_width:.1e}"
            print(f"  {c.name:<6} [{_end(c.lower, '−∞')}, {_end(c.upper, '+∞')}] {c.units}  width {width}  "
                  f"{c.status:<12} {how:>15}  {c.seconds:7.1f} s", flush=True)
            if c.reason:
                print(f"         open: {c.reason}", flush=True)
        print(f"  total {time.perf_counter() - started:.1f} s", flush=True)


if __name__ == "__main__":
    main()
