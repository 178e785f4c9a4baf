"""Certified arm constants (Mm, MM, γ) of serial arms with n = 2 … 7 joints, and how the time grows with n.

    python benchmarks/arm_constants.py                # n = 2..7, relative gap 1e-6
    python benchmarks/arm_constants.py --n 2 3 4 --gap 1e-4
    python benchmarks/arm_constants.py --urdf path/to/ur5_robot.urdf

The arms are DH chains built here, alternately twisted by π/2 (an anthropomorphic pattern), each joint over
[−π, π]. Each line gives the seconds to build the model, then per constant its bracket's relative width, whether
it closed to the gap, how its outer end was proved (the joint-by-joint certificate for Mm and MM where it closes,
else a cover's cells within tolerances.region_max_cells) and its seconds.
"""

from __future__ import annotations

import argparse
import time


def dh_arm(n: int) -> list[dict]:
    rows = []
    for i in range(n):
        length = f"{3 + (i % 3)}/10"
        rows.append({"a": length if i % 2 else "0", "alpha": "pi/2" if i % 2 == 0 else "0", "d": "1/10" if i % 2 == 0 else "0",
                     "mass": f"{max(1, 6 - i)}/2", "com": [f"-{3 + (i % 3)}/20" if i % 2 else "0", "1/50", "0"],
                     "inertia": ["1/100", "0", "0", "1/80", "0", "1/90"]})
    return rows


def arm_table(urdf: str | None = None, n: int = 6) -> dict:
    """The [model] table of a URDF file, or else of the DH chain of n joints, every joint over [−π, π]."""
    if urdf:
        return {"urdf": urdf}
    return {"dh": dh_arm(n), "limits": {f"joint{i + 1}": ["-pi", "pi"] for i in range(n)}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[2, 3, 4, 5, 6, 7], help="joint counts (default 2..7)")
    parser.add_argument("--gap", type=float, default=1e-6, help="relative gap of each bracket (default 1e-6)")
    parser.add_argument("--urdf", help="a URDF file instead of the generated DH chains")
    args = parser.parse_args()
    import sympy

    from lyapcert.checks.arm_constants import arm_constants
    from lyapcert.models.robot_table import arm_from_model_table

    tables = [(args.urdf, arm_table(args.urdf))] if args.urdf else [(f"DH n={n}", arm_table(n=n)) for n in args.n]
    for label, table in tables:
        started = time.perf_counter()
        arm = arm_from_model_table(table, "<benchmark>")
        built = time.perf_counter() - started
        ops = sum(sympy.count_ops(e) for e in arm.model.D)
        print(f"{label}: {arm.model.n} joints, model built in {built:.1f} s ({ops} operations in D)", flush=True)
        for c in arm_constants(arm, relative_gap=args.gap):
            how = " joint-by-joint" if c.method == "chain" else f"{c.cells:>8} cells"
            print(f"  {c.name:<6} [{c.lower:.10g}, {c.upper:.10g}]  width {c.relative_width:.1e}  {c.status:<12} "
                  f"{how:>15}  {c.seconds:7.1f} s", flush=True)
        print(f"  total {time.perf_counter() - started:.1f} s", flush=True)


if __name__ == "__main__":
    main()
