"""The Python API: load a gain set, verify it, synthesize gains, simulate the loop.

Everything here imports its heavy machinery (sympy, scipy, cvxpy, the proof modules) only when called, so
``import lyapcert`` stays fast.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

from lyapcert.core.errors import GainFileError, InputError

__all__ = ["load_gains", "verify", "synthesize", "simulate", "Report"]


def _plain(value: Any, where: str) -> Any:
    """A gain document with NumPy arrays and scalars turned into the Python values a TOML file gives.

    A NumPy float becomes the float of its own shortest decimal text (``np.float32(0.1)`` is 0.1, as written),
    which the gain file reader then takes exactly, as it takes every float."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v, f"{where}.{k}" if where else str(k)) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if type(value).__module__ == "numpy":
        if getattr(value, "ndim", 0) > 0:
            return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
        kind = value.dtype.kind
        if kind == "f":
            return float(str(value))
        if kind in "iu":
            return int(value)
        if kind == "b":
            return bool(value)
        if kind == "U":
            return str(value)
        raise GainFileError("<memory>", where or "(document)", "a number, a boolean or a string",
                            f"a NumPy {value.dtype} value")
    return value


def load_gains(source, proof=None):
    """Read a gain set: a TOML file, or a document given as a dict.

    Parameters
    ----------
    source : str, pathlib.Path, dict or GainSet
        A gain file's path, or the document itself (the same keys as the TOML file). NumPy arrays and
        scalars are accepted wherever numbers are.
    proof : str or Proof, optional
        The proof the gains are for; by default the document's ``proof`` key.

    Returns
    -------
    GainSet
        Every value exact (a float is read as the decimal it is written as).

    Examples
    --------
    >>> import lyapcert
    >>> gains = lyapcert.load_gains("proofs/gains/ecf-transform.paper.toml")
    >>> gains.name
    'paper'
    """
    from lyapcert.core.gainfile import GainSet, load_gain_file, parse_gain_document

    if isinstance(source, GainSet):
        return source
    if isinstance(source, (str, Path)):
        path = Path(source)
        if proof is None:
            import tomllib

            try:
                proof = tomllib.loads(path.read_text(encoding="utf-8")).get("proof")
            except FileNotFoundError:
                raise GainFileError(path, "(file)", "an existing TOML file", "no such file") from None
            except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
                raise GainFileError(path, "(file)", "a readable TOML file", str(exc)) from None
        resolved = _proof(proof, path)
        return load_gain_file(path, resolved.schema, resolved.id)
    if isinstance(source, Mapping):
        document = _plain(source, "")
        resolved = _proof(proof if proof is not None else document.get("proof"), "<memory>")
        document.setdefault("proof", resolved.id)
        return parse_gain_document(document, resolved.schema, resolved.id)
    raise InputError(f"gains: expected a path, a dict or a GainSet, found {type(source).__name__}")


def _proof(proof, where):
    from lyapcert.core.obligation import Proof
    from lyapcert.registry import get_proof

    if isinstance(proof, Proof):
        return proof
    if not isinstance(proof, str):
        raise GainFileError(where, "proof", "a proof id (see `lyapcert list`)", repr(proof))
    return get_proof(proof)


class Report:
    """The outcome of :func:`verify`: every obligation's verdict with its evidence.

    Attributes
    ----------
    verdict : Verdict
        Refuted if any obligation is refuted; proved only if every obligation is proved.
    obligations : list of dict
        One entry per obligation checked: id, label, statement, kind, method, verdict, margin, witness,
        certificates, message and seconds.
    proof_report : ProofReport
        The engine's report this one reads.
    """

    def __init__(self, proof_report):
        self.proof_report = proof_report
        self._body = None

    @property
    def body(self) -> dict:
        if self._body is None:
            self._body = self.proof_report.to_dict()
        return self._body

    @property
    def verdict(self):
        return self.proof_report.verdict

    @property
    def obligations(self) -> list[dict]:
        return self.body["obligations"]

    @property
    def exit_status(self) -> int:
        """What ``lyapcert verify`` would exit with: 0 all met, 1 refuted, 3 inconclusive."""
        from lyapcert.engine.runner import exit_status

        return exit_status(self.proof_report)

    def to_json(self, path=None) -> str:
        """The full result as JSON (the format ``lyapcert recheck`` reads); written to ``path`` if given."""
        text = json.dumps(self.body, indent=2, ensure_ascii=False) + "\n"
        if path is not None:
            from lyapcert.core.outputs import write_atomic

            write_atomic(Path(path), text)
        return text

    def table(self) -> str:
        """The verdict table ``lyapcert verify`` prints."""
        from lyapcert.report import format_report

        return format_report(self.proof_report, exit_code=self.exit_status)

    def __repr__(self) -> str:
        return f"<lyapcert.Report {self.body['proof']}.{self.body['gain_set']['name']}: {self.verdict.value}>"

    def _repr_html_(self) -> str:
        from html import escape

        rows = "".join(
            f"<tr><td>{escape(o['id'])}</td><td>{escape(o['label'])}</td><td>{escape(o['verdict'])}</td>"
            f"<td>{escape(str(o['margin']) if o['margin'] is not None else '—')}</td>"
            f"<td>{escape(o['message'])}</td></tr>" for o in self.obligations)
        return (f"<p><b>{escape(self.body['proof'])}</b> — {escape(self.body['title'])}<br>gain set "
                f"<b>{escape(self.body['gain_set']['name'])}</b>: <b>{escape(self.verdict.value)}</b></p>"
                "<table><thead><tr><th>id</th><th>label</th><th>verdict</th><th>margin</th><th>evidence</th>"
                f"</tr></thead><tbody>{rows}</tbody></table>")


def verify(proof, gains, *, only=None, workers: int = 1, scheduler: str | None = None,
           progress=None) -> Report:
    """Check every obligation of a proof against a gain set.

    Parameters
    ----------
    proof : str or Proof
        A proof id (see ``lyapcert list``) or a :class:`Proof`.
    gains : str, pathlib.Path, dict or GainSet
        As for :func:`load_gains`.
    only : iterable of str, optional
        Check only these obligations (and what they depend on).
    workers : int, default 1
        Split the obligations over this many local Dask worker processes (1: in this process). The
        verdicts are the same either way.
    scheduler : str, optional
        The address of a running Dask cluster (``tcp://HOST:PORT``) to use instead.
    progress : callable, optional
        Called with a line of text as each obligation starts.

    Returns
    -------
    Report

    Examples
    --------
    >>> import lyapcert
    >>> report = lyapcert.verify("ecf-transform", "proofs/gains/ecf-transform.paper.toml")
    >>> report.verdict.value
    'refuted'
    >>> [o["id"] for o in report.obligations if o["verdict"] == "refuted"]
    ['O5-M']
    """
    from lyapcert.engine.execution import executor
    from lyapcert.engine.obligation_units import verify_on
    from lyapcert.registry import get_proof

    resolved = _proof(proof, "proof")
    gain_set = load_gains(gains, resolved)
    selection = set(only) if only is not None else None
    if selection:
        unknown = selection - {o.id for o in resolved.obligations}
        if unknown:
            raise InputError(f"only: unknown obligation(s) {', '.join(sorted(unknown))} of {resolved.id}")
    with executor(workers, scheduler) as pool:
        report = verify_on(pool, resolved, gain_set, progress=progress, only=selection, load_proof=get_proof)
    return Report(report)


def synthesize(proof, *, objective: str | None = None, base=None, options: Mapping | None = None, out=None,
               force: bool = False, progress=None):
    """Search gains meeting every obligation of a proof, re-verify them, and optionally write the gain file.

    Parameters
    ----------
    proof : str or Proof
    objective : str, optional
        One of the proof's objectives (``lyapcert show PROOF``); its default otherwise.
    base : dict, optional
        A gain document supplying the model, target and simulation settings.
    options : dict, optional
        Synthesis options (``lyapcert show PROOF`` lists them), as NAME: value.
    out : str or pathlib.Path, optional
        Where to write the synthesized gain file (refused if it exists, unless ``force``).

    Returns
    -------
    (Report, dict)
        The re-verification and the synthesized gain document.

    Examples
    --------
    >>> import lyapcert
    >>> report, document = lyapcert.synthesize("rigid-position-feedback", objective="min-trace",
    ...                                        options={"margin": "2"})  # doctest: +SKIP
    >>> report.exit_status  # doctest: +SKIP
    0
    """
    from lyapcert.engine.synthesis import synthesize as run_synthesis

    resolved = _proof(proof, "proof")
    report, document, _ = run_synthesis(resolved, _plain(base, "") if base is not None else None, objective,
                                        {str(k): str(v) for k, v in (options or {}).items()},
                                        Path(out) if out is not None else None, force=force, progress=progress)
    return Report(report), document


def simulate(proof, gains, *, progress=None) -> dict:
    """Simulate the proof's closed loop (the same model objects the proof checks).

    Returns
    -------
    dict
        ``ok`` (every run confirms the claim), ``why`` (the reasons when not), ``lines`` (the text
        ``lyapcert simulate`` prints) and ``summary`` (the runs' figures as plain data).

    Examples
    --------
    >>> import lyapcert
    >>> outcome = lyapcert.simulate("rigid-position-feedback",
    ...                             "proofs/gains/rigid-position-feedback.refuted.toml")  # doctest: +SKIP
    >>> outcome["ok"]  # doctest: +SKIP
    False
    """
    from lyapcert.core.results import jsonable
    from lyapcert.engine.runner import build_context

    resolved = _proof(proof, "proof")
    if resolved.simulation is None:
        raise InputError(f"proof '{resolved.id}' declares no simulation")
    ctx = build_context(resolved, load_gains(gains, resolved), progress=progress)
    report = resolved.simulation.report(ctx)
    return {"ok": bool(report.get("ok")), "why": list(report.get("why") or []), "lines": list(report.get("lines") or []),
            "summary": jsonable(report.get("summary"))}
