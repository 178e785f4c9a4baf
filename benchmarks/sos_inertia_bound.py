"""A sum-of-squares lower bound of Mm = inf λmin(M(q)), in floating point: how tight the first level is, and how
large its Gram matrix grows with the arm. A measurement for the way past the covers, not a certificate.

    python benchmarks/sos_inertia_bound.py --n 4         # the DH chain of benchmarks/arm_constants.py
    python benchmarks/sos_inertia_bound.py --urdf path/to/arm.urdf

It solves: maximise μ such that M(θ) − μI = Φ(θ)ᵀ G Φ(θ) with G ⪰ 0, Φ = I_n ⊗ φ and φ = ⊗_k (1, cos θ_k, sin θ_k)
over the coordinates M depends on, matching every Fourier coefficient of M (multipliers up to 2). Then
λmin(M(θ)) ≥ μ everywhere. The value printed is the solver's, with its status: it is not rounded or re-checked, so
it is no proof, and any status but optimal prints no value. It refuses a Gram matrix whose interior-point scaling would not fit in memory.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

#: (1, cos θ, sin θ) times itself, in the Fourier functions (1, cos θ, sin θ, cos 2θ, sin 2θ)
_PRODUCTS = np.zeros((3, 3, 5))
_PRODUCTS[0, 0, 0] = 1
_PRODUCTS[0, 1, 1] = _PRODUCTS[1, 0, 1] = 1
_PRODUCTS[0, 2, 2] = _PRODUCTS[2, 0, 2] = 1
_PRODUCTS[1, 1, [0, 3]] = 0.5, 0.5  # cos² = (1 + cos 2θ)/2
_PRODUCTS[2, 2, [0, 3]] = 0.5, -0.5  # sin² = (1 − cos 2θ)/2
_PRODUCTS[1, 2, 4] = _PRODUCTS[2, 1, 4] = 0.5  # cos·sin = sin 2θ / 2


def _fourier_index(multiplier: int, sine: bool) -> int:
    return 0 if multiplier == 0 else {(1, False): 1, (1, True): 2, (2, False): 3, (2, True): 4}[(multiplier, sine)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", help="a URDF file (default: the DH chain of --n joints)")
    parser.add_argument("--n", type=int, default=4, help="joints of the DH chain (default 4)")
    parser.add_argument("--memory-gib", type=float, default=16.0, help="refuse above this estimate (default 16)")
    args = parser.parse_args()
    import cvxpy as cp
    import scipy.sparse as sparse
    from arm_constants import arm_table

    from lyapcert.certify.trig_eigen_cover import trig_form
    from lyapcert.models.robot_table import arm_from_model_table

    arm = arm_from_model_table(arm_table(args.urdf, args.n), "<benchmark>")
    D = arm.model.D
    symbols = [s for s in arm.domain.symbols if D.has(s)]
    form = trig_form(D, symbols)
    n, d = form.n, len(symbols)
    if form.multipliers.max() > 2:
        raise SystemExit(f"M has multipliers up to {int(form.multipliers.max())}: this basis covers 2")
    size = n * 3 ** d
    svec = size * (size + 1) // 2
    print(f"{n} joints, {d} coordinates: Gram matrix of {size} rows ({svec} unknowns)", flush=True)
    if 8.0 * svec * svec / 2 ** 30 > args.memory_gib:
        raise SystemExit(f"refused: an interior-point scaling of {svec}² entries needs about "
                         f"{8.0 * svec * svec / 2 ** 30:.0f} GiB (--memory-gib {args.memory_gib:g})")
    basis = list(itertools.product(range(3), repeat=d))
    per_basis = 3 ** d
    rows, cols, vals = [], [], []
    for a, alpha in enumerate(basis):
        for b, beta in enumerate(basis):
            product = np.ones(1)
            for k in range(d):
                product = np.kron(product, _PRODUCTS[alpha[k], beta[k]])
            for f in np.nonzero(product)[0]:
                rows.append(f)
                cols.append(a * per_basis + b)
                vals.append(product[f])
    fourier = 5 ** d
    products = sparse.csr_matrix((vals, (rows, cols)), shape=(fourier, per_basis * per_basis))
    coefficients = 0.5 * (form.coefficients.lo + form.coefficients.hi)
    target = np.zeros((n, n, fourier))
    for b in range(form.multipliers.shape[0]):
        f = 0
        for k in range(d):
            f = 5 * f + _fourier_index(int(form.multipliers[b, k]), bool(form.sine[b, k]))
        target[:, :, f] += coefficients[b].reshape(n, n)
    gram = cp.Variable((size, size), PSD=True)
    mu = cp.Variable()
    constant = np.eye(fourier)[0]
    constraints = []
    for i in range(n):
        for j in range(i, n):
            block = gram[i * per_basis:(i + 1) * per_basis, j * per_basis:(j + 1) * per_basis]
            entry = products @ cp.vec(block, order="C")
            constraints.append((entry + mu * constant if i == j else entry) == target[i, j])
    problem = cp.Problem(cp.Maximize(mu), constraints)
    started = time.perf_counter()
    problem.solve(solver="CLARABEL")
    seconds = time.perf_counter() - started
    if problem.status != cp.OPTIMAL or mu.value is None:  # an inaccurate or failed solve bounds nothing
        print(f"  no bound: Clarabel ended {problem.status} after {seconds:.1f} s")
        return
    print(f"  μ = {mu.value:.12g} (optimal, Clarabel, {seconds:.1f} s): inf λmin(M) ≥ μ up to the solver's tolerance")


if __name__ == "__main__":
    main()
