"""Re-check a saved result without any solver.

Checks (1) the result's SHA-256 digest (any edit is detected), (2) every
exact rational certificate (LDLᵀ factors multiply back to the matrix with
positive pivots; witness directions give xᵀQx <= 0), and (3) every symbolic
identity certificate reduces to zero again.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from .errors import RecheckError
from .expression_reader import read_srepr
from .identities import check_zero
from .rational import verify_infeasibility_certificate, verify_psd_certificate
from .runner import RESULT_FORMAT, digest_of

__all__ = ["RecheckOutcome", "recheck_file", "recheck_body"]


@dataclass
class RecheckOutcome:
    digest_ok: bool
    checked: int = 0
    failures: list = field(default_factory=list)  # (obligation id, label, reason)

    @property
    def ok(self) -> bool:
        return self.digest_ok and not self.failures


def recheck_body(body: dict, *, symbolic: bool = True) -> RecheckOutcome:
    if body.get("format") != RESULT_FORMAT:
        raise RecheckError(f"not a lyapcert result (format {body.get('format')!r}, expected {RESULT_FORMAT!r})")
    outcome = RecheckOutcome(digest_ok=body.get("digest") == digest_of(body))
    if not outcome.digest_ok:
        outcome.failures.append(("(result)", "digest", "the digest does not match the content: the file was edited"))
    for obligation in body.get("obligations", []):
        for cert in obligation.get("certificates") or []:
            outcome.checked += 1
            label = cert.get("label", "")
            kind = cert.get("type")
            try:
                if kind in ("ldl-positive-definite", "nonpositive-direction"):
                    ok = verify_psd_certificate(cert)
                elif kind == "lmi-infeasibility":
                    ok = verify_infeasibility_certificate(cert)
                elif kind == "symbolic-identity":
                    ok = (not symbolic) or check_zero(read_srepr(cert["expression"], field=f"{label}: expression")).status == "proved"
                else:
                    ok, label = False, f"{label} (unknown certificate type {kind!r})"
            except (ValueError, KeyError, TypeError, ZeroDivisionError) as exc:
                ok, label = False, f"{label} (malformed: {exc})"
            if not ok:
                outcome.failures.append((obligation.get("id"), label, f"{kind} certificate does not verify"))
    return outcome


def recheck_file(path, *, symbolic: bool = True) -> RecheckOutcome:
    path = Path(path)
    try:
        body = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RecheckError(f"{path}: no such file") from None
    except json.JSONDecodeError as exc:
        raise RecheckError(f"{path}: not valid JSON ({exc})") from None
    return recheck_body(body, symbolic=symbolic)
