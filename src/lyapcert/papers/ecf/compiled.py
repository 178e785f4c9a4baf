"""Paper 000's reduced closed loop as one compiled vector field.

A reduced run takes about a million right-hand-side evaluations (DOP853 with a 5 ms step cap over horizons of
20–60 s). Evaluated in Python, each costs some 30 µs of interpreter work around a few µs of arithmetic. Here the
controller's sympy expressions (the loop coefficients a, β, r, the outputs λ̂, u2, the observer rates) and the
plant's ẍ2 are printed into one numba function. The gains, λd, the reference and the lag are arguments, so one
compilation serves every gain set, run and reference of an observer reading. The loop a·u1 − β|u1| = r is solved
on its sign branches, and the events are the simulator's: a loop that is not uniquely solvable, an error above
the bound, or a non-finite derivative. Before a run starts, the simulator holds the field to the numpy evaluation
of the controller's expressions (with the gain set's exact numbers) at the run's initial states.
"""

from __future__ import annotations

import sympy

from lyapcert.core.expression_reader import as_sympy
from lyapcert.engine.compiled import assignments, compile_source
from lyapcert.papers.ecf.example import S

__all__ = ["FROZEN_NOT_UNIQUE", "FROZEN_FAR", "FROZEN_NOT_FINITE", "GAIN_SYMBOLS", "PARAMETERS", "field_source",
           "compiled_field", "kernel_row", "memory_of"]

#: why a member was frozen (the simulator's event kinds)
FROZEN_NOT_UNIQUE, FROZEN_FAR, FROZEN_NOT_FINITE = 1, 2, 3

#: the gains as symbols: the field reads their values from its parameter vector
GAIN_SYMBOLS = sympy.symbols("G1o G2o G3o H Gv Gd Gf", real=True)
#: the parameter vector p of the field, in order
PARAMETERS = ("G1o", "G2o", "G3o", "H", "Gv", "Gd", "Gf", "lamd", "lag", "margin", "divergence")

_SIGNATURE = "(float64, float64[::1], int64, float64[::1], int64, boolean, boolean[::1], int64[::1], float64[::1])"


def field_source(references, time_symbol, sigma, loop_terms, u1_given_lamhat, outputs, acceleration) -> str:
    """The generated source of ``field(t, y, n, p, reference, lagged, frozen, kind, when)``.

    ``references``: x2d(t) as sympy, in the order of the ``reference`` codes. y holds (x2, ẋ2, x̂2, v̂[, λ̂_f]) as
    blocks of n members; p is the parameter vector ``PARAMETERS``. A frozen member stays at zero derivative; a
    member's first event sets frozen, kind and when. The controller expressions read (x̂2, v̂, s, x2d, ẋ2d, ẍ2d,
    λd, u1, |u1|, λ̂) and the gains ``GAIN_SYMBOLS``; the plant's acceleration reads (x2, ẋ2, u1, u2)."""
    gains = {symbol: f"g_{i}" for i, symbol in enumerate(GAIN_SYMBOLS)}
    names = {S.xh: "xh", S.vh: "vh", sigma: "s", S.x2d: "x2d", S.v2d: "v2d", S.a2d: "a2d", S.lamd: "lamd",
             S.u1: "u1", S.abs_u: "absu", S.lamhat: "lamhat_in", **gains}
    lines = ["def field(t, y, n, p, reference, lagged, frozen, kind, when):",
             "    width = 5 if lagged else 4", "    out = np.zeros(width * n)"]
    lines += [f"    {name} = p[{i}]" for i, name in enumerate(list(gains.values()) + ["lamd", "lag", "margin",
                                                                                    "divergence"])]
    for code, x2d in enumerate(references):
        x2d = as_sympy(x2d)
        ref = [x2d, sympy.diff(x2d, time_symbol), sympy.diff(x2d, time_symbol, 2)]
        lines.append(f"    {'if' if code == 0 else 'elif'} reference == {code}:")
        lines += assignments(["x2d", "v2d", "a2d"], ref, {time_symbol: "t"}, indent="        ", prefix=f"cr{code}_")
    lines += ["    else:", "        raise ValueError('unknown reference code')"]
    lines += ["    for k in range(n):",
              "        if frozen[k]:",
              "            continue",
              "        x2 = y[k]", "        v = y[n + k]", "        xh = y[2 * n + k]", "        vh = y[3 * n + k]",
              "        s = x2 + v - xh - vh",
              "        lf = y[4 * n + k] if lagged else 0.0",
              "        if lagged:",
              # the filter state stands for λ̂ in u1 (49); u1 and |u1| enter as zeros, as in the numpy evaluation
              "            u1 = 0.0", "            absu = 0.0", "            lamhat_in = lf"]
    lines += assignments(["u1_"], [u1_given_lamhat], names, indent="            ", prefix="cu_")
    lines += ["            u1 = u1_", "            unique = True",
              "        else:",
              "            u1 = 0.0", "            absu = 0.0", "            lamhat_in = 0.0"]
    lines += assignments(["a_", "beta_", "r_"], loop_terms, names, indent="            ", prefix="cl_")
    lines += ["            kappa = beta_ / a_ if a_ != 0 else inf",
              "            u1 = r_ / (a_ - beta_) if r_ >= 0 else r_ / (a_ + beta_)",
              "            unique = abs(kappa) < 1 - margin",
              "        absu = abs(u1)", "        lamhat_in = 0.0"]
    lines += assignments(["lamhat_", "u2", "xh_dot", "vh_dot"], outputs, names, indent="        ", prefix="co_")
    lines += assignments(["acc"], [acceleration], {S.x2: "x2", S.v: "v", S.u1: "u1", S.u2: "u2"},
                         indent="        ", prefix="ca_")
    lines += ["        d4 = (lamhat_ - lf) / lag if lagged else 0.0",
              "        spread = max(abs(x2 - x2d), abs(v - v2d), abs(xh - x2), abs(vh - v))",
              "        far = spread > divergence",
              "        finite = isfinite(v) and isfinite(acc) and isfinite(xh_dot) and isfinite(vh_dot) and isfinite(d4)",
              "        if far or not finite or not unique:",
              "            frozen[k] = True",
              f"            kind[k] = {FROZEN_NOT_UNIQUE} if not unique else ({FROZEN_FAR} if far else {FROZEN_NOT_FINITE})",
              "            when[k] = t",
              "            continue",
              "        out[k] = v", "        out[n + k] = acc", "        out[2 * n + k] = xh_dot",
              "        out[3 * n + k] = vh_dot",
              "        if lagged:",
              "            out[4 * n + k] = d4",
              "    return out"]
    return "\n".join(lines) + "\n"


#: the parameter row of ``kernel``: the field's p, then its reference code, lagged flag and member count, then the
#: field's event memory (frozen, kind, when; n members each), which the kernel reads and writes back at every call
ROW_REFERENCE, ROW_LAGGED, ROW_MEMBERS, ROW_MEMORY = len(PARAMETERS), len(PARAMETERS) + 1, len(PARAMETERS) + 2, \
    len(PARAMETERS) + 3

_KERNEL = f"""

def kernel(t, X, P, out):
    n = int(P[0, {ROW_MEMBERS}])
    p = P[0, :{len(PARAMETERS)}].copy()
    frozen = np.empty(n, np.bool_)
    kind = np.empty(n, np.int64)
    when = np.empty(n)
    for k in range(n):
        frozen[k] = P[0, {ROW_MEMORY} + k] != 0.0
        kind[k] = int(P[0, {ROW_MEMORY} + n + k])
        when[k] = P[0, {ROW_MEMORY} + 2 * n + k]
    d = field(t, X[0].copy(), n, p, int(P[0, {ROW_REFERENCE}]), P[0, {ROW_LAGGED}] != 0.0, frozen, kind, when)
    for k in range(n):
        P[0, {ROW_MEMORY} + k] = 1.0 if frozen[k] else 0.0
        P[0, {ROW_MEMORY} + n + k] = kind[k]
        P[0, {ROW_MEMORY} + 2 * n + k] = when[k]
    for j in range(d.size):
        out[0, j] = d[j]
"""


def compiled_field(source: str):
    """The numba-compiled field of ``field_source``, the same field as a batched kernel ``kernel(t, X, P, out)`` of
    one run (X: the state as one row; P: the row of ``kernel_row``, event memory included) for engine.dop853, and
    the seconds numba took. Both come from one compilation."""
    kernel, seconds = compile_source(source + _KERNEL, "kernel", "(float64, float64[:, ::1], float64[:, ::1], "
                                                                 "float64[:, ::1])")
    field = kernel.py_func.__globals__["field"]
    field.compile(_SIGNATURE)  # the signature the simulator calls it with directly
    return field, kernel, seconds


def kernel_row(p, reference: int, lagged: bool, frozen, kind, when):
    """The parameter row of ``compiled_field``'s kernel."""
    import numpy as np

    head = list(p) + [float(reference), 1.0 if lagged else 0.0, float(len(frozen))]
    return np.array([head + [float(f) for f in frozen] + [float(k) for k in kind] + list(map(float, when))])


def memory_of(row, members: int):
    """(frozen, kind, when) as the kernel left them in its parameter row."""
    memory = row[0, ROW_MEMORY:]
    return memory[:members] != 0.0, memory[members:2 * members].astype("int64"), memory[2 * members:3 * members]
