"""How wide the vertex cell bound of λmin(M) is on cells of a given size, and how flat λmin(M) is over the domain:
the two figures that decide how many cells a cover of Mm needs.

    python benchmarks/inertia_cell_bound.py --urdf path/to/ur5_robot.urdf
    python benchmarks/inertia_cell_bound.py --n 5            # the DH chain of benchmarks/arm_constants.py

For cells of half-width h at random centres (seeded), it prints the median and 90th percentile of the bound's excess
over λmin sampled in the cell. Then, from random configurations, the quantiles of λmin(M) relative to the smallest
value sampled.
"""

from __future__ import annotations

import argparse

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", help="a URDF file (default: the DH chain of --n joints)")
    parser.add_argument("--n", type=int, default=6, help="joints of the DH chain (default 6)")
    parser.add_argument("--cells", type=int, default=200, help="cells per half-width (default 200)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    from arm_constants import arm_table

    from lyapcert.certify.interval import Interval
    from lyapcert.certify.one_period import one_period_box
    from lyapcert.certify.region import Box
    from lyapcert.certify.trig_eigen_cover import TrigForm, trig_form, vertex_top_bound
    from lyapcert.models.robot_table import arm_from_model_table

    arm = arm_from_model_table(arm_table(args.urdf, args.n), "<benchmark>")
    D = arm.model.D
    used = [i for i, s in enumerate(arm.domain.symbols) if D.has(s)]
    box = Box(tuple(arm.domain.symbols[i] for i in used), tuple(arm.domain.lower[i] for i in used),
              tuple(arm.domain.upper[i] for i in used))
    form = trig_form(D, list(box.symbols))
    box = one_period_box(D, box, form).box
    lo0, hi0 = box.float_bounds
    d, n = lo0.size, form.n
    # λmax of −M is −λmin(M): the cover of Mm bounds this one
    negated = TrigForm(n, form.multipliers, form.sine, Interval(-form.coefficients.hi, -form.coefficients.lo),
                       form.third)
    coefficients = 0.5 * (form.coefficients.lo + form.coefficients.hi)

    def smallest_eigenvalue(theta):
        angle = theta[:, None, :] * form.multipliers[None]
        basis = np.prod(np.where(form.sine[None], np.sin(angle), np.cos(angle)), axis=2)
        return np.linalg.eigvalsh((basis @ coefficients).reshape(-1, n, n))[:, 0]

    rng = np.random.default_rng(args.seed)
    print(f"{d} coordinates {[str(s) for s in box.symbols]}, {form.multipliers.shape[0]} basis functions, "
          f"multipliers up to {int(form.multipliers.max())}")
    for h in (1.0, 0.5, 0.25, 0.125, 0.0625):
        centres = lo0 + (hi0 - lo0) * rng.random((args.cells, d))
        upper, _ = vertex_top_bound(negated, centres - h, centres + h)
        sampled = np.array([smallest_eigenvalue(c + h * (2 * rng.random((300, d)) - 1)).min() for c in centres])
        excess = sampled - (-upper)  # how far the certified lower bound lies below the sampled minimum
        print(f"  h = {h:<6}: bound below the sampled λmin by {np.median(excess):.3g} (median), "
              f"{np.quantile(excess, 0.9):.3g} (90%); λmin there ≈ {np.median(sampled):.3g}")
    values = smallest_eigenvalue(lo0 + (hi0 - lo0) * rng.random((200_000, d)))
    least = values.min()
    quantiles = np.quantile(values, [0.01, 0.1, 0.5, 0.9, 1.0]) / least - 1
    print(f"  λmin(M) over 200 000 configurations: least {least:.6g}; the 1%, 10%, 50%, 90% and 100% quantiles lie "
          + ", ".join(f"{100 * q:.2f}%" for q in quantiles) + " above it")


if __name__ == "__main__":
    main()
