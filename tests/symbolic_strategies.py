"""hypothesis strategies for sympy expressions: rational combinations of products of given atoms."""

import sympy
from hypothesis import strategies as st


def sums_of_products(atoms, *, bound: int, max_denominator: int, min_factors: int, max_terms: int):
    """Σ cᵢ·(product of up to three atoms), cᵢ rational in [−bound, bound] with denominators ≤ max_denominator."""
    coefficient = st.fractions(min_value=-bound, max_value=bound, max_denominator=max_denominator).map(sympy.Rational)
    monomial = st.lists(st.sampled_from(atoms), min_size=min_factors, max_size=3).map(lambda fs: sympy.Mul(*fs))
    return st.lists(st.tuples(coefficient, monomial), min_size=1, max_size=max_terms).map(
        lambda ts: sympy.Add(*[c * m for c, m in ts]))
