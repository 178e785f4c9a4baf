"""V̇ of paper 001's loop on M as a quadratic form yᵀG(y)y, enclosed over boxes of M's coordinates.

M (spec §3.6) is parametrised by y = (ν, ε̂, p̂, s_r) ∈ R^(12+r): η̂ = +√(1 − |ε̂|²), q = q̂ ⊗ q∞, p = p∞ − p̂,
I_w = U_K s_r − K_I⁻¹off(η̂), so that z = (ν, ε̂, p̂, U_K s_r, w̃) with w̃ = w_d − w(T). Every piece of V̇ has z
as a factor on both sides, so the rate is a quadratic form in y with a matrix that depends on y:

* z = B(y)y: the w̃ rows are exact factorisations of the environment's wrench (w̃_f = k_n e3e3ᵀp̂ and, for E2,
  w̃_m = 2k_tS(e3)[η̂S(n∞) + S(ε̂)S(n∞)]ε̂, from (I − R(q̂))n∞), and B(0) = B0;
* V̇ = zᵀ[PF(z) + ½Ṗ]z + c(1 − η̂)ε̂ᵀω, where PF needs no D⁻¹: the ν rows of P are D·L and those of F are
  D⁻¹Φ, so PF = LᵀΦ + P[:, 6:]F[6:, :]; and 1 − η̂ = |ε̂|²/(1 + η̂).

So G(y) = B(y)ᵀ[PF + ½Ṗ]B(y) + N(y), and an interval evaluation of G over a box encloses G(y) for every y in
it. V̇ along the physical loop equals zᵀPF(z)z + … where the controller's `shortest` quaternion agrees with the
product one (pfp-model O3 proves the product reading exactly): that is η̃ > 0, which ``enclose`` also bounds.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy

from lyapcert.certify import interval_matrix as im
from lyapcert.certify.interval import Interval, interval_constant
from lyapcert.core.errors import ModelError
from lyapcert.models.quaternion import sym_rotation, sym_skew
from lyapcert.papers.pfp.setting import cached_exact

__all__ = ["ManifoldForm", "manifold_form"]


@dataclass(frozen=True)
class ManifoldForm:
    """The exact constants of one loop and certificate, and interval enclosures of G(y) and the V form."""

    loop: object
    params: object
    dimension: int  # 12 + rank K

    #: the coordinates of y that G and Π depend on: ω (0–2) and ε̂ (6–8)
    SHAPE_COORDINATES = (0, 1, 2, 6, 7, 8)

    # ---------------------------------------------------------------- constants (exact, as intervals)

    def _c(self, value) -> Interval:
        return interval_constant(sympy.Rational(value) if not isinstance(value, Interval) else value)

    @cached_property
    def _constants(self) -> dict:
        loop, g, p = self.loop, self.loop.gains, self.params
        exact = cached_exact(loop)
        R_inf = sym_rotation([sympy.Rational(v) for v in loop.q_inf])
        n_inf = R_inf[:, 2]
        diag = lambda pair: [pair[0]] * 3 + [pair[1]] * 3  # noqa: E731
        return {
            "R_inf": im.constant_matrix(R_inf.tolist()), "S_n": im.constant_matrix(sym_skew(n_inf).tolist()),
            "J": [self._c(j) for j in loop.body.J_b], "m": self._c(loop.body.m),
            "E": im.constant_matrix(loop.E_sym().tolist()),
            "eps_inf": [self._c(v) for v in loop.q_tilde_inf[1:]], "eta_inf": self._c(loop.q_tilde_inf[0]),
            "KD": [self._c(v) for v in diag(g.pair("D"))], "KI": [self._c(v) for v in diag(g.pair("I"))],
            "KF": [self._c(v) for v in diag(g.pair("F"))],
            "KF1": [self._c(sympy.Rational(v) + 1) for v in diag(g.pair("F"))],
            "k_PR": self._c(g.k_PR), "k_PP": self._c(g.k_PP), "h": self._c(sympy.Rational(g.k_PR) / (2 * sympy.Rational(g.k_IR))),
            "U": im.constant_matrix(exact["U"].tolist()),
            "beta": self._c(p.beta), "rho": self._c(p.rho),
            "delta": [self._c(v) for v in diag((p.delta_R, p.delta_P))],
            "lam": [self._c(v) for v in diag((p.lam_R, p.lam_P))],
            "gam": [self._c(v) for v in diag((p.gamma_R, p.gamma_P))],
            "c": self._c(2 * sympy.Rational(g.k_PR) + sympy.Rational(p.beta) * sympy.Rational(g.k_DR)),
            "k_n": self._c(loop.env.k_n), "k_t": self._c(loop.env.k_t),
        }

    # ---------------------------------------------------------------- enclosures over a batch of boxes

    def enclose(self, lo: np.ndarray, hi: np.ndarray) -> dict:
        """Interval enclosures over boxes of (ω, ε̂) (``lo``, ``hi`` of shape (N, 6)): G_s = sym G (N, n, n), the V
        form matrix Π = BᵀP(D)B (V − c(η̂ − 1)² = ½yᵀΠy), c(η̂ − 1)², and η̃ (the controller's sign, must stay > 0).

        G and Π depend on y through ω and ε̂ alone (v, p̂ and s_r enter z and F linearly), so an enclosure over a box
        of (ω, ε̂) holds for every y whose ω and ε̂ lie in it, whatever its other coordinates."""
        k = self._constants
        lo, hi = np.atleast_2d(lo), np.atleast_2d(hi)
        N = lo.shape[0]
        omega = [Interval(lo[:, i], hi[:, i]) for i in range(3)]
        eps = [Interval(lo[:, 3 + i], hi[:, 3 + i]) for i in range(3)]
        e2 = eps[0].sqr() + eps[1].sqr() + eps[2].sqr()
        if np.any(e2.hi >= 1):
            raise ModelError("the box reaches |ε̂| = 1 (a half-turn of R̂): M's chart ends there")
        eta = (1 - e2).sqrt()
        batch = (N,)

        R_hat = im.zeros(batch, 3, 3)
        S_eps = _skew(eps, batch)
        for i in range(3):
            for j in range(3):
                diagonal = (1 - 2 * e2 + 2 * eps[i].sqr()) if i == j else 2 * eps[i] * eps[j]
                im.place(R_hat, (..., i, j), diagonal + 2 * eta * im.part(S_eps, (..., i, j)))
        R = im.matmul(R_hat, k["R_inf"])
        columns = [im.part(R, (..., slice(None), j)) for j in range(3)]  # (N, 3) each
        Js = im.zeros(batch, 3, 3)
        for i in range(3):
            for j in range(i, 3):
                entry = None
                for a in range(3):
                    r_i, r_j = im.part(columns[a], (..., i)), im.part(columns[a], (..., j))
                    term = k["J"][a] * (r_i.sqr() if i == j else r_i * r_j)
                    entry = term if entry is None else entry + term
                im.place(Js, (..., i, j), entry)
                im.place(Js, (..., j, i), entry)
        D = im.zeros(batch, 6, 6)
        im.place(D, (..., slice(0, 3), slice(0, 3)), Js)
        for i in range(3, 6):
            im.place(D, (..., i, i), k["m"])
        S_omega = _skew(omega, batch)
        SJ = im.matmul(S_omega, Js)
        Ddot = im.zeros(batch, 6, 6)
        im.place(Ddot, (..., slice(0, 3), slice(0, 3)), SJ + im.transpose(SJ))  # S(ω)J_s − J_sS(ω), J_sS(ω) = −(S(ω)J_s)ᵀ

        # L: P's ν rows are D·L; Φ: F's ν rows are D⁻¹Φ
        L = im.zeros((), 6, 24)
        for i in range(6):
            im.place(L, (i, i), 2.0)
            im.place(L, (i, 12 + i), -k["delta"][i] * k["KI"][i])
        im.place(L, (slice(0, 3), slice(6, 9)), k["E"] * k["beta"])
        for i in range(3):
            im.place(L, (3 + i, 9 + i), -k["rho"])
        Phi = im.zeros(batch, 6, 24)
        im.place(Phi, (..., slice(0, 3), slice(0, 3)), -SJ)  # C = blockdiag(S(ω)J_s, O)
        for i in range(6):
            im.place(Phi, (..., i, i), im.part(Phi, (..., i, i)) - k["KD"][i])
            im.place(Phi, (..., i, 12 + i), k["KI"][i])
            im.place(Phi, (..., i, 18 + i), k["KF1"][i])
        im.place(Phi, (..., slice(0, 3), slice(6, 9)), k["E"] * (-k["k_PR"]))
        for i in range(3):
            im.place(Phi, (..., 3 + i, 9 + i), k["k_PP"])

        F_low = im.zeros(batch, 18, 24)  # rows ε̂, p̂, s, w̃ of F
        for i in range(3):
            im.place(F_low, (..., i, i), 0.5 * eta)
            im.place(F_low, (..., 3 + i, 3 + i), -1.0)
            for j in range(3):
                if i != j:
                    im.place(F_low, (..., i, j), -0.5 * im.part(S_eps, (..., i, j)))
                im.place(F_low, (..., 6 + i, j), k["h"] * k["eps_inf"][i] * eps[j])
        for i in range(6):
            im.place(F_low, (..., 6 + i, 18 + i), 1.0)
        im.place(F_low, (..., slice(12, 18), slice(0, 6)), -self._stiffness(columns[2], batch, k))

        P_low = self._constant_P_rows(k)  # rows 6: of P, columns 6:
        DL = im.matmul(D, L)  # P[0:6, :]
        P_right = im.zeros(batch, 24, 18)  # P[:, 6:]
        im.place(P_right, (..., slice(0, 6), slice(None)), im.part(DL, (..., slice(None), slice(6, 24))))
        im.place(P_right, (..., slice(6, 24), slice(None)), P_low)
        PF = im.matmul(im.transpose(L), Phi) + im.matmul(P_right, F_low)
        DdL = im.matmul(Ddot, L)
        Pdot = im.zeros(batch, 24, 24)
        im.place(Pdot, (..., slice(0, 6), slice(None)), DdL)
        im.place(Pdot, (..., slice(6, 24), slice(0, 6)), im.transpose(im.part(DdL, (..., slice(None), slice(6, 24)))))
        X = PF + Pdot * 0.5

        B = self._B(eps, eta, batch, k)
        Bt = im.transpose(B)
        G = im.matmul(im.matmul(Bt, X), B)
        kappa = k["c"] * e2 / (1 + eta)  # c(1 − η̂) on the ε̂ᵀω coupling
        for i in range(3):
            im.place(G, (..., 6 + i, i), im.part(G, (..., 6 + i, i)) + kappa)
        P_full = im.zeros(batch, 24, 24)
        im.place(P_full, (..., slice(0, 6), slice(None)), DL)
        im.place(P_full, (..., slice(6, 24), slice(0, 6)), im.transpose(im.part(DL, (..., slice(None), slice(6, 24)))))
        im.place(P_full, (..., slice(6, 24), slice(6, 24)), P_low)
        Pi = im.matmul(im.matmul(Bt, P_full), B)
        eta_tilde = eta * k["eta_inf"] - (eps[0] * k["eps_inf"][0] + eps[1] * k["eps_inf"][1]
                                          + eps[2] * k["eps_inf"][2])
        return {"G": im.symmetric_part(G), "Pi": im.symmetric_part(Pi), "eta_tilde": eta_tilde,
                "eta_term": k["c"] * ((1 - eta).sqr())}

    def _stiffness(self, n_b: Interval, batch, k) -> Interval:
        """K(T) with ẇ = K(T)ν, from n_b = Re3 (E1, E2)."""
        K = im.zeros(batch, 6, 6)
        im.place(K, (..., 5, 5), k["k_n"])
        if self.loop.env.name == "E2":
            n = [im.part(n_b, (..., i)) for i in range(3)]
            for i in range(3):
                for j in range(3):
                    entry = (n[2] if i == j else 0.0) - (n[i] if j == 2 else 0.0)
                    if isinstance(entry, Interval):
                        im.place(K, (..., i, j), entry * k["k_t"])
        return K

    def _constant_P_rows(self, k) -> Interval:
        """P[6:, 6:] (18 × 18): the ε̂, p̂, s, w̃ blocks, which do not depend on D."""
        g = self.loop.gains
        P = im.zeros((), 18, 18)
        for i in range(3):
            im.place(P, (i, i), 2 * (2 * self._c(g.k_PR) + k["beta"] * self._c(g.k_DR)))
            im.place(P, (3 + i, 3 + i), 2 * self._c(g.k_PP) + k["rho"] * self._c(g.k_DP))
        for i in range(6):
            im.place(P, (6 + i, 6 + i), 2 * k["lam"][i] * k["KI"][i])
            im.place(P, (6 + i, 12 + i), -k["gam"][i] * k["KI"][i])
            im.place(P, (12 + i, 6 + i), -k["gam"][i] * k["KI"][i])
            im.place(P, (12 + i, 12 + i), k["gam"][i].sqr() * k["KF"][i])
        return P

    def _B(self, eps, eta, batch, k) -> Interval:
        """z = B(y)y on M."""
        n, r = self.dimension, self.dimension - 12
        B = im.zeros(batch, 24, n)
        for i in range(12):
            im.place(B, (..., i, i), 1.0)
        im.place(B, (..., slice(12, 18), slice(12, 12 + r)), k["U"])
        im.place(B, (..., 23, 11), k["k_n"])  # w̃_f = k_n e3 e3ᵀ p̂
        if self.loop.env.name == "E2":
            # w̃_m = 2k_t S(e3)[η̂S(n∞) + S(ε̂)S(n∞)] ε̂
            S_n = k["S_n"]
            inner = im.matmul(_skew(eps, batch), S_n) + S_n * im.part(eta, (..., None, None))
            S_e3 = im.constant_matrix([[0, -1, 0], [1, 0, 0], [0, 0, 0]])
            im.place(B, (..., slice(18, 21), slice(6, 9)), im.matmul(S_e3, inner) * (2 * k["k_t"]))
        return B


def _skew(w, batch) -> Interval:
    S = im.zeros(batch, 3, 3)
    for (i, j), (sign, a) in {(0, 1): (-1, 2), (0, 2): (1, 1), (1, 0): (1, 2), (1, 2): (-1, 0), (2, 0): (-1, 1),
                              (2, 1): (1, 0)}.items():
        im.place(S, (..., i, j), w[a] if sign > 0 else -w[a])
    return S


def manifold_form(loop, params) -> ManifoldForm:
    if loop.env.has_state:
        raise ModelError("E3: M is all of R²⁴ and the certificate is for a conserved level set")
    if loop.readings.s_eta != "eta_hat" or loop.readings.H_form != "eps_hat":
        raise ModelError(f"the form on M is derived for s_eta = eta_hat, H_form = eps_hat ({loop.readings.describe()})")
    U = cached_exact(loop)["U"]
    return ManifoldForm(loop, params, 12 + U.cols)
