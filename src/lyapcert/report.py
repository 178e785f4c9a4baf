"""Text, JSON and JUnit renderings of proof reports. Only this layer and the CLI print."""

from __future__ import annotations

import json
from fractions import Fraction

from lyapcert.core.obligation import consequence_of
from lyapcert.core.outputs import write_atomic

__all__ = ["witness_text", "format_report", "format_margin", "write_json", "format_check_table"]


def format_margin(margin) -> str:
    """A margin in four digits with its sign; a margin recorded as {"float", "exact"} shows its float (the exact
    value stays in the evidence)."""
    if margin is None:
        return "—"
    if isinstance(margin, dict) and "float" in margin:
        margin = margin["float"]
    value = float(margin) if isinstance(margin, (Fraction, int, float)) else None
    if value is None:
        try:
            value = float(margin)
        except (TypeError, ValueError):
            return str(margin)
    return f"{value:+.4g}"


def _short(text: str, width: int) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= width else text[: width - 1] + "…"


def witness_text(witness) -> str:
    def fmt(value):
        if isinstance(value, float):
            return f"{value:.6g}"
        if isinstance(value, Fraction):
            return f"{float(value):.6g}"
        if isinstance(value, list):
            return "[" + ", ".join(fmt(v) for v in value) + "]"
        if isinstance(value, dict):
            return "{" + ", ".join(f"{k}: {fmt(v)}" for k, v in value.items()) + "}"
        return str(value)

    return "; ".join(f"{k} = {fmt(v)}" for k, v in witness.items())


def format_report(report, *, exit_code: int | None = None) -> str:
    proof, gains = report.proof, report.gains
    variants = ", ".join(f"{k}={v}" for section in ("model", "variants", "simulation") for k, v in gains.values.get(section, {}).items()
                         if isinstance(v, str))
    lines = [f"{proof.id} — {proof.title}", f"paper: {proof.paper}",
             f"gain set: {gains.name} ({gains.path})" + (f" — {gains.description}" if gains.description else ""),
             f"variants: {variants or 'defaults'}", ""]
    width = max([5] + [len(o.id) for o in proof.obligations if o.id in report.results])
    header = f"{'id':<{width}} {'kind':<16} {'method':<9} {'verdict':<18} {'margin':>10}  evidence"
    lines += [header, "-" * len(header)]
    for obligation in proof.obligations:
        if obligation.id not in report.results:
            continue
        result = report.results[obligation.id]
        mark = "" if result.verdict.at_least(obligation.required) else " ✗"
        method = obligation.method.split()[0].rstrip(",")
        lines.append(f"{obligation.id:<{width}} {obligation.kind.value:<16} {method:<9} {result.verdict.value + mark:<18} "
                     f"{format_margin(result.margin):>10}  {obligation.label}: {_short(result.message, 90)}")
    witnesses = [(o, report.results[o.id]) for o in proof.obligations
                 if o.id in report.results and report.results[o.id].witness]
    if witnesses:
        lines += ["", "Witnesses (re-evaluated independently):"]
        for obligation, result in witnesses:
            meaning = consequence_of(obligation.kind, result) or ""
            lines.append(f"  {obligation.id} {obligation.label} — {meaning}")
            lines.append(f"      {witness_text(result.witness)}")
    summary = report.summary()
    lines += ["", "What the verdicts mean for the theorem:"]
    lines.append("  hypotheses not met:      " + (", ".join(summary["hypotheses_not_met"]) or "none"))
    lines.append("  proof steps invalid:     " + (", ".join(summary["proof_steps_invalid"]) or "none"))
    lines.append("  consequences of those:   " + (", ".join(summary["refuted_as_consequences"]) or "none"))
    lines.append("  conclusion refuted by:   " + (", ".join(summary["conclusion_refuted_by"]) or "none"))
    chain = [f"{o.id} ⇐ {', '.join(o.depends_on)}" for o in proof.obligations if o.depends_on]
    if chain:
        lines.append("  argument structure:      " + "; ".join(chain))
    lines.append("")
    status = f" (exit {exit_code})" if exit_code is not None else ""
    lines.append(f"verdict: {report.verdict.value}{status} — {len(report.results)} obligations in {report.seconds:.1f} s"
                 + (f", {report.execution}" if getattr(report, "execution", None) else ""))
    lines.append("versions: " + ", ".join(f"{k} {v}" for k, v in report.versions.items()))
    tol = report.tolerances
    lines.append(f"tolerances: LMI back-off {tol.lmi_backoff}, sim rtol/atol {tol.sim_rtol}/{tol.sim_atol}, "
                 f"seed {tol.seed} (all: --json)")
    return "\n".join(lines)


def write_json(report, path) -> dict:
    """Write a report (a ProofReport, or the dict of one) as JSON, atomically."""
    body = report if isinstance(report, dict) else report.to_dict()
    write_atomic(path, json.dumps(body, indent=2, ensure_ascii=False) + "\n")
    return body


def format_check_table(rows) -> str:
    """rows: (proof id, gain set, obligation id, expected, actual, margin, ok)."""
    wp = max([len("proof")] + [len(r[0]) for r in rows])
    wg = max([len("gain set")] + [len(r[1]) for r in rows])
    wi = max([len("id")] + [len(r[2]) for r in rows])
    header = f"{'proof':<{wp}} {'gain set':<{wg}} {'id':<{wi}} {'expected':<18} {'verdict':<18} {'margin':>10}  ok"
    lines = [header, "-" * len(header)]
    for proof_id, gain_set, obligation_id, expected, actual, margin, ok in rows:
        lines.append(f"{proof_id:<{wp}} {gain_set:<{wg}} {obligation_id:<{wi}} {expected:<18} {actual:<18} "
                     f"{format_margin(margin):>10}  {'yes' if ok else 'NO'}")
    return "\n".join(lines)
