"""The premise D(q) ≻ 0 at every configuration, which Sec. 3.1's limit argument (O10) stands on.

V = ½ĖᵀMnĖ + ½EᵀKpE bounds E and Ė only when Mn(q) ≻ 0, and Ë is bounded (Barbalat's uniform continuity) only
when Mn(q) is bounded away from singular along the motion: with E bounded, q stays in a bounded set, where a
continuous Mn that is positive definite at every q is uniformly so. The premise is shown exactly:

* paper 002's two-link arm (point masses m2 at the tips): Mn22 = m2·l2² and det Mn = m2·l1²·l2²·(m1 + m2·sin²q2),
  an identity checked with the gain set's parameters, both positive when the masses and lengths are;
* an arm of your own: from its links (``robot_description.positive_definite_everywhere``).
"""

from __future__ import annotations

import sympy

from lyapcert.models.robot_description import positive_definite_everywhere

__all__ = ["inertia_positive_everywhere"]


def inertia_positive_everywhere(model, description=None) -> tuple[bool, str]:
    """(holds, why) for D(q) ≻ 0 at every q: ``description`` is the arm of your own the model was built from
    (None: paper 002's planar two-link arm, ``model`` with its parameters' values)."""
    if description is not None:
        return positive_definite_everywhere(description)
    m1, m2, l1, l2 = (model.values[name] for name in ("m1", "m2", "l1", "l2"))
    q2 = model.q[1]
    c = sympy.Dummy("c")
    D = model.D.xreplace({sympy.cos(q2): c})
    if D.free_symbols - {c}:
        return False, f"Mn depends on more than cos q2 ({sorted(map(str, D.free_symbols - {c}))}): not the two-link arm"
    # sin²q2 = 1 − c²: the determinant's closed form, exactly, as a polynomial identity in c
    residual = sympy.expand(D.det() - m2 * l1**2 * l2**2 * (m1 + m2 * (1 - c**2)))
    corner = sympy.expand(D[1, 1] - m2 * l2**2)
    positive = all(v > 0 for v in (m1, m2, l1, l2))
    holds = residual == 0 and corner == 0 and positive
    return holds, (f"Mn22 = m2·l2² and det Mn = m2·l1²·l2²·(m1 + m2·sin²q2) (exact identities: "
                   f"{residual == 0 and corner == 0}), with m1, m2, l1, l2 = {m1}, {m2}, {l1}, {l2} > 0: {positive}; "
                   "so Mn(q) ≻ 0 at every q" if holds else
                   f"Mn(q) ≻ 0 at every q is not shown: identities {residual == 0 and corner == 0}, "
                   f"m1, m2, l1, l2 = {m1}, {m2}, {l1}, {l2} positive: {positive}")
