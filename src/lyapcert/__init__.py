"""lyapcert: machine-checked Lyapunov proof obligations for robot controllers.

A proof is a list of named obligations (paper equation labels, kinds, methods)
checked against a gain set; every check returns a :class:`Result` carrying a
:class:`Verdict` (proved / holds-numerically / refuted / inconclusive) and its
evidence (margins, exact certificates, witnesses, solver status, timing).

>>> import lyapcert
>>> report = lyapcert.verify("ecf-transform", "proofs/gains/ecf-transform.paper.toml")  # doctest: +SKIP
>>> report.verdict                                                                      # doctest: +SKIP
<Verdict.REFUTED: 'refuted'>
"""

from lyapcert.core.version import __version__  # noqa: E402

from lyapcert.core import errors as _errors  # noqa: E402
from lyapcert.core.errors import *  # noqa: E402,F401,F403 - the error tree, named once in core.errors.__all__
from lyapcert.core.results import Result, Verdict  # noqa: E402
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances  # noqa: E402
from lyapcert.api import Report, load_gains, simulate, synthesize, verify  # noqa: E402

__all__ = [
    "__version__",
    "verify",
    "load_gains",
    "synthesize",
    "simulate",
    "Report",
    "Verdict",
    "Result",
    "Tolerances",
    "DEFAULT_TOLERANCES",
    *_errors.__all__,
]
