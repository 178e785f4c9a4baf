"""The Lyapunov function of paper 001, (9)–(10), its candidate variant (spec §5), and the tangent space of M.

P has the block pattern (ν, ε̂, p̂, s, w̃) of sizes (6, 3, 3, 6, 6):

    [ 2D   βD[E;O]          −ρD[O;I]        −DΔK_I    O     ]
    [  ·   2(2K_PR+βK_DR)    O               O         O     ]
    [  ·   ·                 2K_PP+ρK_DP     O         O     ]
    [  ·   ·                 ·               2ΛK_I    −ΓK_I  ]
    [  ·   ·                 ·               ·         Γ²K_F ]

with Δ = blockdiag(δ_R, δ_P), Λ = blockdiag(λ_R, λ_P), Γ = blockdiag(γ_R, γ_P). The printed (10) is
δ_R = δ_P = δ, γ_R = γ_P = γ and Λ = blockdiag(ρ, β) (``Lambda = swap``: blockdiag(β, ρ)).
V = ½zᵀPz + c(η̂ − 1)², c = 2k_PR + βk_DR.
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np
import sympy

from lyapcert.papers.pfp.loop import PfpLoop
from lyapcert.core.expression_reader import as_sympy

__all__ = ["PParams", "printed_params", "sym_P", "numeric_P", "tangent_basis", "reduced_matrix", "lyapunov_rate",
           "lyapunov_value", "range_basis", "PARAM_NAMES"]

PARAM_NAMES = ("beta", "rho", "delta_R", "delta_P", "lam_R", "lam_P", "gamma_R", "gamma_P")


@dataclass(frozen=True)
class PParams:
    beta: object
    rho: object
    delta_R: object
    delta_P: object
    lam_R: object
    lam_P: object
    gamma_R: object
    gamma_P: object

    def as_dict(self) -> dict:
        return {n: getattr(self, n) for n in PARAM_NAMES}


def printed_params(beta, gamma, delta, rho, Lambda: str = "printed") -> PParams:
    lam = (rho, beta) if Lambda == "printed" else (beta, rho)
    return PParams(beta, rho, delta, delta, lam[0], lam[1], gamma, gamma)


def _blocks(values):
    r, p = values
    return sympy.diag(*([as_sympy(r)] * 3 + [as_sympy(p)] * 3))


def sym_P(loop: PfpLoop, params: PParams, D=None) -> sympy.Matrix:
    """P as a sympy matrix (entries may contain the parameters as symbols); D defaults to D(R∞)."""
    g = loop.gains
    D = loop.D_inf() if D is None else D
    E = loop.E_sym()
    beta, rho = as_sympy(params.beta), as_sympy(params.rho)
    KI, KF = g.sym("I"), g.sym("F")
    Delta, Lam, Gam = (_blocks((params.delta_R, params.delta_P)), _blocks((params.lam_R, params.lam_P)),
                       _blocks((params.gamma_R, params.gamma_P)))
    P = sympy.zeros(24, 24)
    P[0:6, 0:6] = 2 * D
    P[0:6, 6:9] = beta * D * sympy.Matrix.vstack(E, sympy.zeros(3, 3))
    P[0:6, 9:12] = -rho * D * sympy.Matrix.vstack(sympy.zeros(3, 3), sympy.eye(3))
    P[0:6, 12:18] = -D * Delta * KI
    P[6:9, 6:9] = 2 * (2 * sympy.Rational(g.k_PR) + beta * sympy.Rational(g.k_DR)) * sympy.eye(3)
    P[9:12, 9:12] = (2 * sympy.Rational(g.k_PP) + rho * sympy.Rational(g.k_DP)) * sympy.eye(3)
    P[12:18, 12:18] = 2 * Lam * KI
    P[12:18, 18:24] = -Gam * KI
    P[18:24, 18:24] = Gam ** 2 * KF
    for i in range(24):
        for j in range(i):
            P[i, j] = P[j, i]
    return P


def numeric_P(loop: PfpLoop, params: PParams, D: np.ndarray, *, constant_part: bool = True) -> np.ndarray:
    """P(D) for a stack of inertia matrices D (…, 6, 6); without the constant part it is the linear map
    D ↦ P(D) − P(0), which gives Ṗ from Ḋ."""
    g = loop.gains
    E = np.array(loop.E_sym().tolist(), float)
    f = {k: float(v) for k, v in params.as_dict().items()}
    KI, KF = g.diag("I"), g.diag("F")
    delta = np.array([f["delta_R"]] * 3 + [f["delta_P"]] * 3)
    lam = np.array([f["lam_R"]] * 3 + [f["lam_P"]] * 3)
    gam = np.array([f["gamma_R"]] * 3 + [f["gamma_P"]] * 3)
    P = np.zeros(D.shape[:-2] + (24, 24))
    P[..., 0:6, 0:6] = 2 * D
    P[..., 0:6, 6:9] = f["beta"] * D[..., :, 0:3] @ E
    P[..., 0:6, 9:12] = -f["rho"] * D[..., :, 3:6]
    P[..., 0:6, 12:18] = -D * (delta * KI)[None, :]
    if constant_part:
        c = 2 * float(g.k_PR) + f["beta"] * float(g.k_DR)
        P[..., 6:9, 6:9] = 2 * c * np.eye(3)
        P[..., 9:12, 9:12] = (2 * float(g.k_PP) + f["rho"] * float(g.k_DP)) * np.eye(3)
        P[..., 12:18, 12:18] = np.diag(2 * lam * KI)
        P[..., 12:18, 18:24] = np.diag(-gam * KI)
        P[..., 18:24, 18:24] = np.diag(gam ** 2 * KF)
    return _mirror_upper(P)


#: the nonzero blocks of P above its diagonal blocks, as (rows, columns)
_UPPER_BLOCKS = ((slice(0, 6), slice(6, 9)), (slice(0, 6), slice(9, 12)), (slice(0, 6), slice(12, 18)),
                 (slice(12, 18), slice(18, 24)))
_D_UPPER = np.triu_indices(6, 1)


def _mirror_upper(P: np.ndarray) -> np.ndarray:
    """P symmetric from its upper triangle, in place: the values np.triu(P) + np.triu(P, 1)ᵀ gives, without two
    full-size temporaries per call (a stack of 40 000 matrices is 180 MB each). The 6×6 block of 2D is mirrored
    entry by entry, D being symmetric only up to rounding; the other diagonal blocks are multiples of I or diagonal."""
    i, j = _D_UPPER
    P[..., j, i] = P[..., i, j]
    for rows, columns in _UPPER_BLOCKS:
        P[..., columns, rows] = np.swapaxes(P[..., rows, columns], -1, -2)
    return P


def lyapunov_value(loop, params, z, eta_hat, R):
    D = loop.body.inertia(R)
    P = numeric_P(loop, params, D)
    c = 2 * float(loop.gains.k_PR) + float(params.beta) * float(loop.gains.k_DR)
    return 0.5 * np.einsum("...i,...ij,...j->...", z, P, z) + c * (eta_hat - 1) ** 2


def lyapunov_rate(loop, params, z, eta_hat, R, z_dot, eta_dot):
    """V̇ = zᵀPż + ½zᵀṖz + 2c(η̂ − 1)η̂̇, Ṗ from Ḋ = blockdiag(S(ω)J_s − J_sS(ω), O)."""
    D = loop.body.inertia(R)
    P = numeric_P(loop, params, D)
    Pdot = numeric_P(loop, params, loop.body.inertia_rate(R, z[..., 0:3]), constant_part=False)
    c = 2 * float(loop.gains.k_PR) + float(params.beta) * float(loop.gains.k_DR)
    return (np.einsum("...i,...ij,...j->...", z, P, z_dot) + 0.5 * np.einsum("...i,...ij,...j->...", z, Pdot, z)
            + 2 * c * (eta_hat - 1) * eta_dot)


def range_basis(K: sympy.Matrix) -> sympy.Matrix:
    """An exact basis U_K of range K: the coordinate axes in range K when they span it (E1, E2 at n_b = e3,
    E3; then U_K is orthonormal), otherwise the column space as sympy returns it."""
    rank = K.rank()
    axes = [sympy.eye(K.rows)[:, j] for j in range(K.rows) if sympy.Matrix.hstack(K, sympy.eye(K.rows)[:, j]).rank() == rank]
    if len(axes) == rank:
        return sympy.Matrix.hstack(*axes) if axes else sympy.zeros(K.rows, 0)
    return sympy.Matrix.hstack(*K.columnspace())


def tangent_basis(loop: PfpLoop):
    """B0: x = (ν, ε̂, p̂, s_r) ↦ z = (ν, ε̂, p̂, U_K s_r, K(−2ε̂; p̂)) (spec §3.6), with U_K."""
    K = loop.K_inf()
    U = range_basis(K)
    r = U.cols
    B = sympy.zeros(24, 12 + r)
    B[0:12, 0:12] = sympy.eye(12)
    B[12:18, 12:12 + r] = U
    B[18:24, 6:9] = -2 * K[:, 0:3]
    B[18:24, 9:12] = K[:, 3:6]
    return B, U


def reduced_matrix(F0: sympy.Matrix, B0: sympy.Matrix):
    """A_r with F0B0 = B0A_r when it exists: A_r = (B0ᵀB0)⁻¹B0ᵀF0B0 and the exact residual F0B0 − B0A_r.

    The products and the solve are exact, over the entries' own domain (ℚ for the shipped loops) with sympy's
    DomainMatrix: the same numbers as Matrix arithmetic gives, about ten times sooner (the gain scans derive
    A_r for dozens of loops)."""
    from sympy.polys.matrices import DomainMatrix
    from sympy.polys.matrices.exceptions import DMNonInvertibleMatrixError

    F, B = DomainMatrix.from_Matrix(F0).unify(DomainMatrix.from_Matrix(B0))
    F, B = F.to_field(), B.to_field()
    FB = F * B
    try:
        A_r = (B.transpose() * B).lu_solve(B.transpose() * FB)
    except DMNonInvertibleMatrixError:  # as Matrix.LUsolve says it, for the callers that catch ValueError
        raise ValueError("Matrix det == 0; not invertible.") from None
    return A_r.to_Matrix(), (FB - B * A_r).to_Matrix()
