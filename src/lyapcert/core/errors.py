"""Exception tree of lyapcert.

Every error the toolkit raises on purpose derives from :class:`LyapcertError`
and also from the builtin that matches its meaning, so callers may catch
either (the python-control convention).
"""

__all__ = [
    "LyapcertError",
    "InputError",
    "GainFileError",
    "ModelError",
    "SolverError",
    "IntegrationError",
    "RecheckError",
    "InternalInconsistency",
]


class LyapcertError(Exception):
    """Base class of every lyapcert error."""


class InputError(LyapcertError, ValueError):
    """Bad user input (CLI argument, API argument)."""


class GainFileError(InputError):
    """A gain file is malformed; the message names the file, field, expected and found."""

    def __init__(self, path, field, expected, found):
        self.path, self.field, self.expected, self.found = str(path), field, expected, found
        super().__init__(f"{self.path}: field '{field}': expected {expected}, found {found}")


class ModelError(LyapcertError, ValueError):
    """A model or proof declaration is inconsistent (wrong shape, missing symbol)."""


class SolverError(LyapcertError, RuntimeError):
    """A numerical solver could not be run at all (not: returned a non-optimal status)."""


class IntegrationError(LyapcertError, RuntimeError):
    """solve_ivp failed; carries the solver's own message."""


class RecheckError(InputError):
    """A file given to recheck is not a readable lyapcert result (missing, not JSON, or of the wrong shape).
    A result that reads but fails its checks is not an error: recheck reports it and exits 1."""


class InternalInconsistency(LyapcertError, AssertionError):
    """Two independent checks disagree (e.g. one proves what the other refutes).

    This is a bug in lyapcert or in a proof declaration, never a verdict.
    """
