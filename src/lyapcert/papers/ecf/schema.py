"""Gain-file fields and model objects shared by the three paper-000 proofs
(ecf-transform, ecf-observer, ecf-separation)."""

from __future__ import annotations

from lyapcert.papers.ecf.example import EcfGains, ObserverReading, PrintedModel
from lyapcert.core.gainfile import Choice, Scalar, Schema

__all__ = ["ecf_schema", "ecf_build", "REFERENCE_KINDS"]

REFERENCE_KINDS = ("ramp", "const", "sin")


def ecf_schema(obligation_ids) -> Schema:
    return Schema({
        "gains": {
            "G1o": Scalar("observer gain G1o of (50)", default=-7),
            "G2o": Scalar("observer gain G2o of (49)", default="11/2"),
            "G3o": Scalar("observer gain G3o of (48)", default="1/20"),
            "H": Scalar("bound H of Assumption 1(2), the 4Hs|u1| term of (49)", sign="nonnegative", default="3/20"),
            "Gv": Scalar("controller gain Gv (51)–(52)", default=7),
            "Gd": Scalar("controller gain Gd (51)–(52)", default=12),
            "Gf": Scalar("force gain Gf (51)", default=1),
        },
        "reference": {
            "kind": Choice("desired motion: 'ramp' x2d = t (paper), 'const' x2d = 1, 'sin' x2d = 1 + 0.5 sin t",
                           REFERENCE_KINDS, default="ramp"),
            "lambda_d": Scalar("desired contact force λd", default=10),
        },
        "initial": {
            "x2": Scalar("x2(0)", default=1), "x2dot": Scalar("ẋ2(0)", default=1),
            "xhat2": Scalar("x̂2(0)", default="1/2"), "vhat": Scalar("v̂(0), the estimate of ẋ2", default="1/2"),
            "lambda": Scalar("printed λ(0) (checked by O35, not imposed)", default=4),
            "lambdahat": Scalar("printed λ̂(0) (checked by O35, not imposed)", default=3),
        },
        "region": {
            "W": Scalar("box(W): |ẋ2|, |v̂| ≤ W for the observer certificate", sign="positive", default=3),
            "u1_bound": Scalar("|u1| ≤ U for the refined observer certificate", sign="positive", default=20),
            "rho": Scalar("ρ of Theorem 3: ‖e1‖ < ρ", sign="positive", default="1/2"),
            "horizon": Scalar("time horizon [s] over which the reference is bounded (uniformity in t)",
                              sign="positive", default=20),
        },
        "variants": {
            "P_struct": Choice("observer certificate: 'structured' (P2C̄ᵀC̄ = 0 imposed) or 'free'",
                               ("structured", "free"), default="structured"),
            "eps1": Choice("ε1 of (31): 'printed' min{δ1/2, δ1/2} or 'rho' min{ρ/2, δ1/2}", ("printed", "rho"),
                           default="printed"),
            "theta": Choice("perturbation bound: 'product' θ1θ2 or 'composite' Lipschitz bound",
                            ("product", "composite"), default="product"),
        },
        "simulation": {
            "t_final": Scalar("horizon of the Sec. IV run [s]", sign="positive", default=20),
            "scope": Choice("'full': paper run, sensitivity runs (O38) and basin scan (O34); 'basin': paper run and "
                            "basin scan; 'paper-run': the paper run and its DAE cross-check only",
                            ("full", "basin", "paper-run"), default="full"),
        },
    }, obligation_ids=tuple(obligation_ids))


def ecf_build(gains, tolerances):
    g = EcfGains.from_gainset(gains)
    return {"g": g, "reading": ObserverReading(), "model": PrintedModel(), "reference": gains["reference.kind"],
            "lamd": gains["reference.lambda_d"]}
