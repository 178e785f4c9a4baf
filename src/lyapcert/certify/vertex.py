"""Vertex reduction for matrices affine in bounded trigonometric features.

If Q(q) = A0 + Σ wᵢ(q) Aᵢ where each feature wᵢ is sin or cos of a linear
form aᵢ·q with rational coefficients and the aᵢ are linearly independent,
then q ↦ w(q) maps onto the box [-1, 1]^k. λmax and the spectral norm are
convex and λmin is concave in w, so their extreme values over q are attained
at the 2^k vertices. The premises are verified symbolically here; the
reduction is refused (ValueError) when they fail.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import sympy

from lyapcert.core.errors import ModelError

__all__ = ["Vertex", "VertexReduction", "reduce_to_vertices"]


@dataclass(frozen=True)
class Vertex:
    features: tuple  # values of the features, each ±1
    configuration: tuple  # an exact q attaining them
    matrix: sympy.Matrix  # exact Q at the vertex


@dataclass(frozen=True)
class VertexReduction:
    features: tuple
    vertices: tuple
    premises: str

    def to_dict(self):
        return {
            "features": [str(f) for f in self.features],
            "premises": self.premises,
            "vertices": [
                {"features": list(map(int, v.features)), "configuration": [str(c) for c in v.configuration]}
                for v in self.vertices
            ],
        }


def _linear_form(argument, coordinates):
    row = [sympy.diff(argument, q) for q in coordinates]
    if any(not c.is_Rational for c in row) or sympy.simplify(argument - sum(c * q for c, q in zip(row, coordinates))) != 0:
        raise ModelError(f"feature argument {argument} is not a rational linear form in {coordinates}")
    return row


@functools.lru_cache(maxsize=64)
def _vertex_configurations(coordinates: tuple, features: tuple) -> tuple:
    """For each sign pattern of the features, an exact configuration attaining it. This depends on the features
    alone (not on the matrix), so a sweep over gains finds it once."""
    rows = []
    for feature in features:
        if feature.func not in (sympy.sin, sympy.cos):
            raise ModelError(f"feature {feature} is not sin or cos of a linear form")
        rows.append(_linear_form(feature.args[0], list(coordinates)))
    if sympy.Matrix(rows).rank() != len(features):
        raise ModelError("feature arguments are linearly dependent; their ranges are not independent")
    out = []
    for signs in itertools.product((-1, 1), repeat=len(features)):
        targets = []
        for feature, s in zip(features, signs):
            if feature.func is sympy.sin:
                targets.append(sympy.pi / 2 if s > 0 else -sympy.pi / 2)
            else:
                targets.append(sympy.Integer(0) if s > 0 else sympy.pi)
        system = sympy.Matrix(rows)
        # pick the configuration with free coordinates zero (least squares on a full-row-rank system)
        solution = system.T * (system * system.T).inv() * sympy.Matrix(targets)
        configuration = tuple(sympy.nsimplify(c) for c in solution)
        check = [sympy.simplify(f.subs(dict(zip(coordinates, configuration))) - s) for f, s in zip(features, signs)]
        if any(c != 0 for c in check):
            raise ValueError("internal: vertex configuration does not attain the feature values")
        out.append((tuple(signs), configuration))
    return tuple(out)


def reduce_to_vertices(matrix, coordinates, features) -> VertexReduction:
    matrix = sympy.Matrix(matrix)
    coordinates, features = tuple(coordinates), tuple(features)
    placeholders = sympy.symbols(f"w0:{len(features)}")
    configurations = _vertex_configurations(coordinates, features)
    replaced = matrix.xreplace(dict(zip(features, placeholders)))
    left = replaced.free_symbols & set(coordinates)
    if left:
        raise ModelError(f"matrix depends on {sorted(map(str, left))} outside the features {features}")
    for w in placeholders:
        if any(sympy.diff(e, w, 2) != 0 for e in replaced):
            raise ModelError(f"matrix is not affine in the feature {w}")
    vertices = []
    for signs, configuration in configurations:
        vertex_matrix = sympy.Matrix(replaced.subs(dict(zip(placeholders, signs))))
        vertices.append(Vertex(signs, configuration, sympy.simplify(vertex_matrix)))
    premises = (
        f"features {', '.join(map(str, features))} are sin/cos of linearly independent rational linear forms "
        f"in {', '.join(map(str, coordinates))}, so they range independently over [-1, 1]; the matrix is "
        "affine in them (verified symbolically): convex functions of it (λmax, ‖·‖₂) and concave ones (λmin) "
        "take their extreme values at the vertices"
    )
    return VertexReduction(features, tuple(vertices), premises)
