"""Does a field a saved result records agree with the same field re-derived?

Numbers agree within a relative tolerance and nothing else is loose: text agrees when its words are the same and
its numbers agree, JSON trees when they have the same keys and lengths and every leaf agrees. Two kinds of leaf
are of the run, not of the mathematics, and are passed over: a timing (a key ``seconds``) and the particulars of a
solver's report (under a key ``solver``, only its status is compared: a replayed LMI names no solver, iterations
or time).
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

__all__ = ["PRINTED_RELATIVE_TOLERANCE", "STORED_RELATIVE_TOLERANCE", "numbers_agree", "text_agrees",
           "text_begins_with", "disagreements"]

#: a number stored at full precision (a margin, a value, a number in the details, either part of an exact pair):
#: room for floating-point differences between machines and library builds, and no more
STORED_RELATIVE_TOLERANCE = 1e-9
#: a number printed in text (a message): one unit in the fourth significant digit, the coarsest rounding a
#: re-derived message prints (its numbers are written with at least four, as ``report.format_margin`` does)
PRINTED_RELATIVE_TOLERANCE = 1e-3

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_EXACT_PAIR = {"float", "exact"}


def numbers_agree(a, b, tolerance: float) -> bool:
    """|a − b| ≤ tolerance · max(|a|, |b|): relative, so a sign never flips within it and zero agrees only with
    zero. An infinity agrees only with itself, NaN only with NaN."""
    if a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
        return True
    if any(isinstance(v, float) and not math.isfinite(v) for v in (a, b)):
        return False
    a, b = Fraction(a), Fraction(b)
    return abs(a - b) <= Fraction(tolerance) * max(abs(a), abs(b))


def _split(text: str) -> tuple[list[str], list[float]]:
    return _NUMBER.split(text), [float(n) for n in _NUMBER.findall(text)]


def text_agrees(recorded: str, again: str, tolerance: float = PRINTED_RELATIVE_TOLERANCE) -> bool:
    """The same words between the numbers, and each number within ``tolerance`` of its re-derived counterpart."""
    if recorded == again:
        return True
    if not (isinstance(recorded, str) and isinstance(again, str)):
        return False
    (words_a, numbers_a), (words_b, numbers_b) = _split(recorded), _split(again)
    return (words_a == words_b and len(numbers_a) == len(numbers_b)
            and all(numbers_agree(x, y, tolerance) for x, y in zip(numbers_a, numbers_b)))


def text_begins_with(recorded: str, again: str) -> bool:
    """``recorded`` is ``again`` (as :func:`text_agrees` reads it) followed by a clause of its own ("; ...")."""
    if not (isinstance(recorded, str) and isinstance(again, str)):
        return False
    if text_agrees(recorded, again):
        return True
    return any(text_agrees(recorded[:clause.start()], again) for clause in re.finditer("; ", recorded))


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _exact(value) -> Fraction | None:
    try:
        return Fraction(value["exact"])
    except (ValueError, ZeroDivisionError, TypeError):
        return None


def disagreements(recorded, again, where: str = "") -> list[str]:
    """The paths (``details.cover.cells``, ``margin.exact``) at which a recorded JSON value and its re-derivation
    disagree; empty when they agree."""
    if isinstance(again, dict) and set(again) == _EXACT_PAIR:
        if not (isinstance(recorded, dict) and set(recorded) == _EXACT_PAIR):
            return [where]
        exact_a, exact_b = _exact(recorded), _exact(again)
        out = [] if exact_a is not None and exact_b is not None and numbers_agree(
            exact_a, exact_b, STORED_RELATIVE_TOLERANCE) else [f"{where}.exact"]
        if not (_number(recorded["float"]) and numbers_agree(recorded["float"], again["float"], STORED_RELATIVE_TOLERANCE)):
            out.append(f"{where}.float")
        return out
    if isinstance(again, dict):
        if not isinstance(recorded, dict):
            return [where]
        out = [f"{where}.{key}".lstrip(".") for key in sorted(set(recorded) ^ set(again))]
        for key in again:
            if key not in recorded or key == "seconds":
                continue
            path = f"{where}.{key}".lstrip(".")
            if key == "solver" and isinstance(again[key], dict):
                if not isinstance(recorded[key], dict) or recorded[key].get("status") != again[key].get("status"):
                    out.append(f"{path}.status")
                continue
            out += disagreements(recorded[key], again[key], path)
        return out
    if isinstance(again, list):
        if not isinstance(recorded, list) or len(recorded) != len(again):
            return [where]
        return [p for k, (a, b) in enumerate(zip(recorded, again)) for p in disagreements(a, b, f"{where}[{k}]")]
    if isinstance(again, bool) or again is None or isinstance(recorded, bool) or recorded is None:
        return [] if recorded is again or (type(recorded) is type(again) and recorded == again) else [where]
    if isinstance(again, int) and isinstance(recorded, int):
        return [] if recorded == again else [where]  # a count is exact
    if _number(again):
        return [] if _number(recorded) and numbers_agree(recorded, again, STORED_RELATIVE_TOLERANCE) else [where]
    if isinstance(again, str):
        return [] if text_agrees(recorded, again) else [where]
    return [] if recorded == again else [where]
