"""JUnit XML of verification results, for the test report of a CI server (Jenkins, GitLab, GitHub).

One ``testsuite`` per gain set (named ``PROOF.SET``), one ``testcase`` per obligation with classname ``PROOF.SET``
and the obligation id as name. A case:

- passes when its verdict is the one the gain file expects (or, with no expectation, reaches the obligation's
  required strength). A refutation that the gain file records is a pass, and its evidence says "refuted, as
  expected";
- is *skipped*, with the reason, when it passes with an inconclusive verdict: nothing was decided there;
- *fails* otherwise, with the expected and the actual verdict as the message and the evidence as the body;
- is an *error* when it fails because its check raised (the traceback is in the body).

The per-obligation verdict, expectation, margin, method and label are properties of the suite, named
``ID.verdict`` and so on: Jenkins' JUnit schema allows properties on a suite, not on a case. Every case also
carries its evidence as ``system-out``. Built with the standard library's ElementTree; every control character of a
text is written as a visible escape (``\\x1b``), which keeps the document well-formed XML 1.0.
"""

from __future__ import annotations

import json
import socket
import xml.etree.ElementTree as ET
from datetime import datetime, timezone

from lyapcert.core.results import Verdict
from lyapcert.core.text import visible

__all__ = ["junit_xml", "case_outcome"]

_KNOWN = {v.value: v for v in Verdict}


def case_outcome(entry: dict) -> str:
    """'passed', 'skipped', 'failed' or 'error' for one obligation entry of a result body."""
    verdict = _KNOWN.get(entry.get("verdict"), Verdict.INCONCLUSIVE)
    expected = entry.get("expected")
    if expected is not None:
        ok = entry.get("verdict") == expected
    else:
        ok = verdict.at_least(_KNOWN.get(entry.get("required"), Verdict.PROVED))
    if ok:
        return "skipped" if verdict is Verdict.INCONCLUSIVE else "passed"
    return "error" if (entry.get("details") or {}).get("traceback") else "failed"


def _expectation(entry: dict) -> str:
    return entry["expected"] if entry.get("expected") is not None else f"at least {entry.get('required')}"


def _evidence(entry: dict) -> str:
    verdict, expected = entry.get("verdict"), _expectation(entry)
    agreed = entry.get("expected") is not None and verdict == entry.get("expected")
    lines = [
        f"{entry.get('id')} {entry.get('label', '')}: {verdict}" + (", as expected" if agreed else f" (expected {expected})"),
        f"statement: {entry.get('statement', '')}",
        f"math: {entry.get('math', '')}",
        f"method: {entry.get('method', '')}",
        f"message: {entry.get('message', '')}",
    ]
    if entry.get("margin") is not None:
        units = f" {entry['margin_units']}" if entry.get("margin_units") else ""
        lines.append(f"margin: {entry['margin']}{units}")
    if entry.get("witness") is not None:
        lines.append(f"witness: {json.dumps(entry['witness'], ensure_ascii=False, default=str)}")
    if entry.get("consequence"):
        lines.append(f"consequence: {entry['consequence']}")
    if entry.get("caused_by"):
        lines.append(f"caused by: {', '.join(entry['caused_by'])}")
    if entry.get("certificates"):
        lines.append(f"certificates: {len(entry['certificates'])} (in the JSON result)")
    lines.append(f"seconds: {entry.get('seconds', 0)}")
    return "\n".join(lines)


def _property(parent, name: str, value) -> None:
    ET.SubElement(parent, "property", name=name, value="" if value is None else str(value))


def _suite(root, body: dict, timestamp: str, hostname: str) -> dict:
    name = f"{body['proof']}.{body['gain_set']['name']}"
    entries = body.get("obligations", [])
    outcomes = [case_outcome(entry) for entry in entries]
    counts = {kind: outcomes.count(kind) for kind in ("failed", "error", "skipped")}
    seconds = sum(float(entry.get("seconds") or 0) for entry in entries)
    suite = ET.SubElement(root, "testsuite", name=name, tests=str(len(entries)), failures=str(counts["failed"]),
                          errors=str(counts["error"]), skipped=str(counts["skipped"]), time=f"{seconds:.3f}",
                          timestamp=timestamp, hostname=hostname)
    properties = ET.SubElement(suite, "properties")
    _property(properties, "verdict", body.get("verdict"))
    _property(properties, "digest", body.get("digest"))
    _property(properties, "lyapcert", (body.get("versions") or {}).get("lyapcert"))
    for entry in entries:
        for key in ("verdict", "expected", "margin", "method", "label"):
            value = _expectation(entry) if key == "expected" else entry.get(key)
            _property(properties, f"{entry.get('id')}.{key}", value)
    for entry, outcome in zip(entries, outcomes):
        case = ET.SubElement(suite, "testcase", classname=name, name=str(entry.get("id")),
                             time=f"{float(entry.get('seconds') or 0):.3f}")
        evidence = _evidence(entry)
        message = f"expected {_expectation(entry)}, got {entry.get('verdict')}: {entry.get('message', '')}"
        if outcome == "failed":
            ET.SubElement(case, "failure", message=message, type="verdict").text = evidence
        elif outcome == "error":
            ET.SubElement(case, "error", message=message, type="check-raised").text = (
                evidence + "\n\n" + str(entry["details"]["traceback"]))
        elif outcome == "skipped":
            ET.SubElement(case, "skipped", message=f"inconclusive, as allowed: {entry.get('message', '')}")
        ET.SubElement(case, "system-out").text = evidence
    return {"tests": len(entries), "failures": counts["failed"], "errors": counts["error"], "time": seconds}


def _well_formed(root) -> None:
    """Every control character of every attribute and text written as a visible escape: XML 1.0 forbids most of
    them, and a gain set's name, a message or a traceback may hold any. A text keeps its line breaks."""
    for element in root.iter():
        for key, value in element.attrib.items():
            element.set(key, visible(value))
        if element.text:
            element.text = visible(element.text, keep_layout=True)


def junit_xml(bodies: list[dict], *, name: str = "lyapcert", timestamp: str | None = None,
              hostname: str | None = None) -> str:
    """The JUnit XML document of these result bodies (``ProofReport.to_dict()``), one suite each."""
    # ISO 8601 in UTC without an offset: the form Ant's JUnit schema gives the attribute
    timestamp = timestamp or datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
    hostname = hostname or socket.gethostname()
    root = ET.Element("testsuites", name=name)
    totals = [_suite(root, body, timestamp, hostname) for body in bodies]
    for key in ("tests", "failures", "errors"):
        root.set(key, str(sum(t[key] for t in totals)))
    root.set("time", f"{sum(t['time'] for t in totals):.3f}")
    _well_formed(root)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
