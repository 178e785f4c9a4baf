"""LMIs of paper 001: local V̇ ≺ 0 for the printed P (O16–O17) and the candidate P_c (O23).

For fixed γ (or Γ) P is affine in the remaining constants, so each grid point is one SDP:
maximise t with  P − εI ⪰ tI (or B0ᵀPB0 − εI ⪰ tI)  and  −B0ᵀSym(PF0)B0 ⪰ tI  (B0 = I in R²⁴),
optionally with (11) as LMIs (ρ ≥ k_Iλ_Mδ² is the 2×2 LMI [[ρ, δ], [δ, 1/(k_Iλ_M)]] ⪰ 0). The
margin t is common to all blocks. Every optimal point is rounded to rationals and re-checked exactly
(lmi.solve_lmi); only that makes a certificate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from lyapcert.core.affinity import shared_memo

import numpy as np
import sympy

from lyapcert.certify.lmi import AffineMatrix, LmiProblem, solve_lmi
from lyapcert.core.errors import ModelError
from lyapcert.exact.rational import to_fraction
from lyapcert.papers.pfp.lyapunov import PParams, printed_params, sym_P
from lyapcert.papers.pfp.setting import cached_exact
from lyapcert.papers.pfp.symbols import rat

__all__ = ["condition11_blocks", "gamma_grid", "printed_problem", "candidate_problem", "grid_search", "BETA", "RHO", "DELTA",
           "CANDIDATE_VARIABLES", "candidate_grid"]

BETA, RHO, DELTA = sympy.symbols("beta rho delta", positive=True)
CANDIDATE_VARIABLES = sympy.symbols("beta rho delta_R delta_P lam_R lam_P", positive=True)
EPSILON = sympy.Rational(1, 1000)
LOWER = Fraction(1, 10**6)


def gamma_grid(points: int, lo_exp: float = -3.0, hi_exp: float = 1.5, sign: int = 1) -> list:
    return [sign * Fraction(float(g)).limit_denominator(10**6) for g in np.logspace(lo_exp, hi_exp, points)]


def candidate_grid(points: int) -> list:
    """O23's grid: γ_R ∈ −[10^−2.5, 10^0.5], γ_P ∈ −[10^−3.5, 10^−0.5], ``points`` log-spaced values each."""
    return [(-Fraction(float(a)).limit_denominator(10**6), -Fraction(float(b)).limit_denominator(10**6))
            for a in np.logspace(-2.5, 0.5, points) for b in np.logspace(-3.5, -0.5, points)]


#: the grid's constants, kept symbolic while a problem's matrices are derived once per loop
GAMMA, GAMMA_R, GAMMA_P = sympy.symbols("gamma gamma_R gamma_P")


def _matrices(loop, P, space: str, positivity: str, extra=()) -> list:
    exact = cached_exact(loop)
    F0, B0 = exact["F0"], exact["B0"]
    S = P * F0 + F0.T * P
    Q = -(S if space == "R24" else B0.T * S * B0)
    Pm = B0.T * P * B0 if positivity == "M" else P
    return [("P − εI" if positivity != "M" else "B0ᵀPB0 − εI", Pm - EPSILON * sympy.eye(Pm.rows)),
            ("−Sym(PF0)" if space == "R24" else "−B0ᵀSym(PF0)B0", Q), *extra]


@dataclass(frozen=True)
class _ParametricProblem:
    """An LMI problem whose data are polynomials over ℚ in the grid's constants: each matrix entry a list of
    (exponents of the constants, rational coefficient) for the constant part and for each variable."""

    variables: tuple
    blocks: tuple  # (label, constant terms, {variable name: terms}), terms[i][j] = ((exponents, Fraction), …)

    @staticmethod
    def derive(matrices, variables, constants) -> "_ParametricProblem":
        names = [str(v) for v in variables]
        blocks = []
        for label, matrix in matrices:
            matrix = sympy.Matrix(matrix)
            n = matrix.rows
            constant = [[() for _ in range(n)] for _ in range(n)]
            coefficients = {name: [[() for _ in range(n)] for _ in range(n)] for name in names}
            for i in range(n):
                for j in range(n):
                    entry = matrix[i, j]
                    if entry == 0:
                        continue
                    try:
                        if entry.has(sympy.Float):  # Poly would coerce it to ℚ; from_sympy refuses it, as it must
                            raise sympy.polys.polyerrors.CoercionFailed(entry)
                        poly = sympy.Poly(entry, *variables, *constants, domain="QQ")
                    except (sympy.PolynomialError, sympy.polys.polyerrors.CoercionFailed) as exc:
                        raise ModelError(f"LMI {label}: coefficient is not rational ({exc})") from None
                    by_slot = {}
                    for monomial, c in poly.as_dict(native=True).items():
                        degrees, exponents = monomial[:len(variables)], monomial[len(variables):]
                        if sum(degrees) > 1:
                            raise ModelError(f"LMI {label}: not affine in {', '.join(names)}")
                        slot = names[degrees.index(1)] if sum(degrees) else None
                        by_slot.setdefault(slot, []).append((exponents, Fraction(int(c.numerator), int(c.denominator))))
                    for slot, terms in by_slot.items():
                        (constant if slot is None else coefficients[slot])[i][j] = tuple(sorted(terms))
            for rows in (constant, *coefficients.values()):  # symmetric as polynomials, so at every point
                if any(rows[i][j] != rows[j][i] for i in range(n) for j in range(i)):
                    raise ModelError(f"LMI {label}: matrix is not symmetric")
            freeze = lambda rows: tuple(tuple(row) for row in rows)  # noqa: E731
            blocks.append((label, freeze(constant), {k: freeze(v) for k, v in coefficients.items()}))
        return _ParametricProblem(tuple(names), tuple(blocks))

    def at(self, values) -> LmiProblem:
        """The problem at rational values of the constants (in the order ``derive`` was given them): the exact data
        AffineMatrix.from_sympy reads from the matrices built at those values."""
        values = [to_fraction(v) for v in values]
        powers = {}  # exponents -> the product of the values' powers, computed once per point

        def evaluate(terms):
            total = Fraction(0)
            for exponents, c in terms:
                if exponents not in powers:
                    powers[exponents] = math.prod((v ** e for v, e in zip(values, exponents)), start=Fraction(1))
                total += c * powers[exponents]
            return total

        freeze = lambda rows: tuple(tuple(evaluate(t) for t in row) for row in rows)  # noqa: E731
        inequalities = tuple(AffineMatrix(label, freeze(constant), {k: freeze(v) for k, v in coefficients.items()})
                             for label, constant, coefficients in self.blocks)
        return LmiProblem(self.variables, inequalities, None, bounds={n: (LOWER, None) for n in self.variables})


def condition11_blocks(loop):
    g = loop.gains
    lam = rat(loop.body.lambda_max)
    kI = rat(max(g.k_IP, g.k_IR))
    one = lambda e: sympy.Matrix([[e]])  # noqa: E731
    return [("(11) k_DP − ρλ_M", one(rat(g.k_DP) - RHO * lam)), ("(11) k_DR − 2βλ_M", one(rat(g.k_DR) - 2 * BETA * lam)),
            ("(11) ρk_FR − k_I", one(RHO * rat(g.k_FR) - kI)), ("(11) βk_FP − k_I", one(BETA * rat(g.k_FP) - kI)),
            ("(11) ρ ≥ k_Iλ_Mδ²", sympy.Matrix([[RHO, DELTA], [DELTA, 1 / (kI * lam)]])),
            ("(11) β ≥ k_Iλ_Mδ²", sympy.Matrix([[BETA, DELTA], [DELTA, 1 / (kI * lam)]]))]


def printed_problem(loop, gamma, *, Lambda="printed", space="M", positivity="R24", with11=False) -> LmiProblem:
    return _printed_parametric(loop, Lambda, space, positivity, with11).at([gamma])


def candidate_problem(loop, gamma_R, gamma_P) -> LmiProblem:
    return _candidate_parametric(loop).at([gamma_R, gamma_P])


# P is affine in the LMI's variables for fixed γ and polynomial in γ, so a grid's problems are one derivation per
# loop evaluated at each γ, instead of the 24×24 symbolic products at every grid point
@shared_memo(maxsize=64)
def _printed_parametric(loop, Lambda, space, positivity, with11) -> _ParametricProblem:
    P = sym_P(loop, printed_params(BETA, GAMMA, DELTA, RHO, Lambda))
    extra = condition11_blocks(loop) if with11 else ()
    return _ParametricProblem.derive(_matrices(loop, P, space, positivity, extra), (BETA, DELTA, RHO), (GAMMA,))


@shared_memo(maxsize=16)
def _candidate_parametric(loop) -> _ParametricProblem:
    b, r, dR, dP, lR, lP = CANDIDATE_VARIABLES
    P = sym_P(loop, PParams(b, r, dR, dP, lR, lP, GAMMA_R, GAMMA_P))
    return _ParametricProblem.derive(_matrices(loop, P, "M", "M"), CANDIDATE_VARIABLES, (GAMMA_R, GAMMA_P))


def grid_search(make_problem, grid, tolerances, *, stop_at_first: bool = False, progress=None) -> dict:
    """Solve the problem at every grid point; the best exact certificate and the per-point record."""
    best, rows = None, []
    for k, point in enumerate(grid):
        solution = solve_lmi(make_problem(point), tolerances)
        row = {"point": point, "status": solution.status, "t (float)": solution.float_margin,
               "exact": solution.exact_ok}
        rows.append(row)
        if progress and k % 10 == 0:
            progress(f"LMI grid {k + 1}/{len(grid)}")
        ok = solution.exact_ok and solution.margin is not None and solution.margin > 0
        if ok and (best is None or solution.margin > best[1].margin):
            best = (point, solution)
            if stop_at_first:
                break
    floats = [r["t (float)"] for r in rows if r["t (float)"] is not None and r["status"] == "optimal"]
    return {"best": best, "rows": rows, "best float t": max(floats) if floats else None,
            "statuses": sorted({r["status"] for r in rows})}
