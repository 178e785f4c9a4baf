"""The one reader of expressions that come from outside: gain files, the command line, saved results.

Text is parsed by Python's ``ast`` (a parser only: nothing is evaluated) and the tree is walked against a
whitelist, building sympy objects directly. Nothing from outside ever reaches ``sympify``, ``parse_expr``,
``eval`` or ``exec``. Two grammars:

* ``read_expression``: numbers, the declared names, ``pi`` and ``E``, + − * / **, the named functions, and
  (where asked for) nested lists as a matrix. Powers take integer exponents of at most ``MAX_EXPONENT``.
* ``read_srepr``: the ``sympy.srepr`` form lyapcert writes its identity certificates in, restricted to the
  constructors those certificates use, with literal arguments only.

Limits on the text's length, its nesting depth, its node count and the size of every exact number keep a
hostile or careless input from exhausting memory or the stack. Every refusal is an ``ExpressionError``
(a ``ValueError``) naming the field, what was expected and what was found.
"""

from __future__ import annotations

import ast
import keyword
import sys
from collections.abc import Mapping
from contextlib import contextmanager

import sympy

from lyapcert.core.errors import InputError

__all__ = ["ExpressionError", "read_expression", "read_srepr", "as_sympy", "check_variable_name", "CLAIM_FUNCTIONS",
           "MAX_LENGTH", "MAX_DEPTH", "MAX_EXPONENT", "MAX_BITS"]

MAX_LENGTH = 10_000  # characters of one expression
MAX_SREPR_LENGTH = 5_000_000  # characters of one saved certificate expression
MAX_DEPTH = 100  # nesting of brackets and calls (a long sum is not nesting)
MAX_NODES = 20_000
#: terms and operators of one saved certificate expression: its characters bound it, as MAX_NODES does a gain
#: file's; an own arm's identity (paper 002's (40) for three joints) has 27 301
MAX_SREPR_NODES = 1_000_000
MAX_EXPONENT = 64
MAX_BITS = 4096  # of the numerator and denominator of every exact number built

CONSTANTS = {"pi": sympy.pi, "E": sympy.E}
CLAIM_FUNCTIONS = {"sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan, "exp": sympy.exp, "log": sympy.log,
                   "sqrt": sympy.sqrt, "Abs": sympy.Abs, "abs": sympy.Abs, "atan": sympy.atan, "sinh": sympy.sinh,
                   "cosh": sympy.cosh, "tanh": sympy.tanh}


class ExpressionError(InputError, ValueError):
    def __init__(self, field: str, expected: str, found: str):
        self.field, self.expected, self.found = field, expected, found
        super().__init__(f"{field}: expected {expected}, found {found}")


def check_variable_name(name, field: str) -> str:
    """``name`` if it can be a variable of an expression: an identifier that is not a Python keyword and not a
    name this reader already gives a meaning (``pi``, ``E``, a function such as ``sin``): declared as a
    variable, such a name would mean two things in one claim."""
    if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
        raise ExpressionError(field, "a variable name such as x1", repr(name))
    if name in CONSTANTS or name in CLAIM_FUNCTIONS:
        what = "a constant" if name in CONSTANTS else "a function"
        raise ExpressionError(field, "a variable name such as x1", f"{name!r}, which expressions read as {what}")
    return name


def _shown(text: str) -> str:
    return repr(text) if len(text) <= 60 else repr(text[:57] + "...")


def _parse(text, field: str, expected: str, max_length: int, max_nodes: int = MAX_NODES) -> ast.AST:
    if not isinstance(text, str):
        raise ExpressionError(field, expected, f"a {type(text).__name__}")
    if len(text) > max_length:
        raise ExpressionError(field, f"{expected} of at most {max_length} characters", f"{len(text)} characters")
    depth = deepest = 0
    for ch in text:  # the parser recurses on brackets: refuse deep nesting before it does
        depth += ch in "([{"
        depth -= ch in ")]}"
        deepest = max(deepest, depth)
    if deepest > MAX_DEPTH:
        raise ExpressionError(field, f"{expected} nested at most {MAX_DEPTH} deep", f"{deepest} levels of brackets")
    try:
        with _recursion_room(len(text)):  # CPython builds the tree of a long sum recursively
            tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        reason = exc.msg if isinstance(exc, SyntaxError) else type(exc).__name__
        raise ExpressionError(field, expected, f"{_shown(text)} (not readable: {reason})") from None
    count = sum(1 for _ in ast.walk(tree))
    if count > max_nodes:
        raise ExpressionError(field, f"{expected} of at most {max_nodes} terms and operators", f"{count}")
    return tree.body


@contextmanager
def _recursion_room(length: int):
    previous = sys.getrecursionlimit()
    sys.setrecursionlimit(max(previous, 2 * min(length, MAX_LENGTH) + 2000))
    try:
        yield
    finally:
        sys.setrecursionlimit(previous)


def _unparsed(node) -> str:
    try:
        return _shown(ast.unparse(node))
    except RecursionError:
        return "(an expression)"


def _bounded(value, field: str, text: str):
    """Refuse exact numbers too large to be a real input (nested powers grow past any limit on one exponent)."""
    if isinstance(value, sympy.Rational) and max(abs(value.p).bit_length(), abs(value.q).bit_length()) > MAX_BITS:
        raise ExpressionError(field, f"numbers of at most {MAX_BITS} bits", f"a larger number in {_shown(text)}")
    return value


def _chain(node, ops):
    """The operands and operators of a left-associated chain a op b op c ..., without recursion."""
    operands, operators = [], []
    while isinstance(node, ast.BinOp) and isinstance(node.op, ops):
        operands.append(node.right)
        operators.append(node.op)
        node = node.left
    operands.append(node)
    return operands[::-1], operators[::-1]


def read_expression(text, names: Mapping[str, sympy.Basic] | None = None, *, field: str = "expression",
                    functions: Mapping | None = None, constants: Mapping | None = None, matrix: bool = False,
                    expected: str | None = None, max_length: int = MAX_LENGTH, unknown_hint: str = ""):
    """An exact sympy expression (or a Matrix, with ``matrix=True`` and nested-list text) from ``text``.

    ``names``: the symbols the text may use, by name; ``functions``: the callable names (default none);
    ``constants``: pi and E by default."""
    names = dict(names or {})
    functions = dict(functions or {})
    constants = CONSTANTS if constants is None else dict(constants)
    expected = expected or ("an expression in " + ", ".join(sorted(set(names) | set(constants)))
                            if names else "a number or an arithmetic expression in rationals and pi, such as \"pi/2\"")
    tree = _parse(text, field, expected, max_length)

    def refuse(found: str):
        raise ExpressionError(field, expected, found)

    def walk(node, depth: int):
        if depth > MAX_DEPTH:
            refuse(f"{_shown(text)} (nested more than {MAX_DEPTH} deep)")
        if isinstance(node, ast.Constant):
            value = node.value
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                refuse(f"{value!r} in {_shown(text)}")
            if isinstance(value, float):
                if value != value or value in (float("inf"), float("-inf")):
                    refuse(f"{_shown(text)} (a number beyond the floating-point range)")
                return _bounded(sympy.Rational(repr(value)), field, text)
            return _bounded(sympy.Integer(value), field, text)
        if isinstance(node, ast.Name):
            if node.id in names:
                return names[node.id]
            if node.id in constants:
                return constants[node.id]
            refuse(f"the unknown symbol {node.id!r}" + (f" (declared: {', '.join(sorted(names))})" if names else "")
                   + unknown_hint)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            operand = walk(node.operand, depth + 1)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)):
            operands, operators = _chain(node, (ast.Add, ast.Sub))
            terms = [walk(operands[0], depth + 1)]
            terms += [walk(o, depth + 1) * (1 if isinstance(op, ast.Add) else -1) for o, op in zip(operands[1:], operators)]
            return _finite(sympy.Add(*terms), node)
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Mult, ast.Div)):
            operands, operators = _chain(node, (ast.Mult, ast.Div))
            value = walk(operands[0], depth + 1)
            for o, op in zip(operands[1:], operators):
                right = walk(o, depth + 1)
                if isinstance(op, ast.Div) and right == 0:
                    refuse(f"{_shown(text)} (a division by zero)")
                value = _bounded(value * right if isinstance(op, ast.Mult) else value / right, field, text)
            return _finite(value, node)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            base, exponent = walk(node.left, depth + 1), walk(node.right, depth + 1)
            if not (exponent.is_Integer and abs(int(exponent)) <= MAX_EXPONENT):
                refuse(f"the power {_unparsed(node)} (integer exponents up to {MAX_EXPONENT} only; "
                       "use sqrt for a square root)")
            if base == 0 and exponent < 0:
                refuse(f"{_shown(text)} (a division by zero)")
            if base.is_Rational and abs(base.p).bit_length() * abs(int(exponent)) > MAX_BITS:
                refuse(f"{_shown(text)} (a number of more than {MAX_BITS} bits)")
            return _finite(_bounded(base ** exponent, field, text), node)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            if node.func.id not in functions:
                allowed = f" (allowed: {', '.join(sorted(functions))})" if functions else ""
                refuse(f"the function {node.func.id!r}{allowed}")
            if len(node.args) != 1:
                refuse(f"{node.func.id} with {len(node.args)} arguments (one expected)")
            return _finite(functions[node.func.id](walk(node.args[0], depth + 1)), node)
        if isinstance(node, ast.List) and matrix and depth == 0:
            rows = node.elts
            if not rows or not all(isinstance(r, ast.List) and r.elts for r in rows) \
                    or len({len(r.elts) for r in rows}) != 1:
                refuse(f"{_shown(text)} (a matrix is a list of equally long rows, [[a, b], [c, d]])")
            return sympy.Matrix([[walk(e, depth + 2) for e in r.elts] for r in rows])
        kinds = {"Compare": "a comparison", "List": "a list", "Call": "a call of something other than a named function",
                 "Attribute": "an attribute", "Subscript": "an index", "Tuple": "a tuple", "BoolOp": "a logical operator"}
        refuse(f"{_unparsed(node)} ({kinds.get(type(node).__name__, 'this construct')} is not allowed here)")

    def _finite(value, node):
        if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            refuse(f"{_unparsed(node)} (undefined: it divides by zero)")
        return value

    return walk(tree, 0)


# ------------------------------------------------------------------ srepr (saved identity certificates)

_SREPR_CALLS = {"Add": sympy.Add, "Mul": sympy.Mul, "Pow": sympy.Pow, "sin": sympy.sin, "cos": sympy.cos,
                "tan": sympy.tan, "exp": sympy.exp, "log": sympy.log, "Abs": sympy.Abs, "sign": sympy.sign,
                "Tuple": sympy.Tuple, "Derivative": sympy.Derivative, "Subs": sympy.Subs}
_SREPR_ATOMS = {"pi": sympy.pi, "Pi": sympy.pi, "Exp1": sympy.E, "Zero": sympy.Integer(0), "One": sympy.Integer(1),
                "NegativeOne": sympy.Integer(-1), "Half": sympy.Rational(1, 2)}
_SREPR_NAMES = {"pi": sympy.pi, "E": sympy.E, "I": sympy.I}
_ASSUMPTIONS = {"real", "positive", "negative", "nonnegative", "nonpositive", "integer", "finite", "nonzero",
                "commutative"}


def read_srepr(text, *, field: str = "certificate expression"):
    """A sympy expression from the ``srepr`` text of a saved identity certificate."""
    expected = "a sympy srepr expression of a lyapcert identity certificate"
    tree = _parse(text, field, expected, MAX_SREPR_LENGTH, MAX_SREPR_NODES)

    def refuse(found: str):
        raise ExpressionError(field, expected, found)

    def literal(node, kinds):
        if isinstance(node, ast.Constant) and isinstance(node.value, kinds) and not (
                isinstance(node.value, bool) and bool not in kinds):
            return node.value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and int in kinds:
            inner = literal(node.operand, (int,))
            return -inner
        refuse(f"{_unparsed(node)} where a literal was expected")

    def walk(node, depth: int):
        if depth > MAX_DEPTH * 5:
            refuse(f"an expression nested more than {MAX_DEPTH * 5} deep")
        if isinstance(node, ast.List):
            return [walk(e, depth + 1) for e in node.elts]
        if isinstance(node, ast.Name) and node.id in _SREPR_NAMES:
            return _SREPR_NAMES[node.id]
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Call):  # Function('f')(x): f applied
            f = walk(node.func, depth + 1)
            if not isinstance(f, sympy.core.function.UndefinedFunction) or node.keywords:
                refuse("a call of something other than an undefined function")
            return f(*[walk(a, depth + 1) for a in node.args])
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)):
            refuse(f"{_unparsed(node)} (only constructor calls are allowed)")
        name, args, keywords = node.func.id, node.args, node.keywords
        if name in ("Symbol", "Dummy"):
            if len(args) != 1 or any(k.arg not in _ASSUMPTIONS | {"dummy_index"} for k in keywords):
                refuse(f"{name}(...) with arguments other than a name and assumptions")
            options = {k.arg: literal(k.value, (bool, int)) for k in keywords if k.arg != "dummy_index"}
            label = literal(args[0], (str,))
            index = [literal(k.value, (int,)) for k in keywords if k.arg == "dummy_index"]
            if name == "Symbol" and index:
                refuse("Symbol(...) with a dummy_index")
            # a Dummy becomes a plain symbol named by its name and index (an identity holds for any value of it);
            # two Dummies of one name but different indices stay two symbols
            if name == "Dummy":
                label = f"_dummy_{label}" + (f"_{index[0]}" if index else "")
            return sympy.Symbol(label, **options)
        if keywords:
            refuse(f"{name}(...) with keyword arguments")
        if name == "Integer":
            if len(args) != 1:
                refuse("Integer(...) with other than one argument")
            return _bounded(sympy.Integer(literal(args[0], (int,))), field, "the certificate")
        if name == "Rational":
            if len(args) != 2:
                refuse("Rational(...) with other than two arguments")
            p, q = literal(args[0], (int,)), literal(args[1], (int,))
            if q == 0:
                refuse("Rational(p, 0)")
            return _bounded(sympy.Rational(p, q), field, "the certificate")
        if name in _SREPR_ATOMS and not args:
            return _SREPR_ATOMS[name]
        if name == "Function" and len(args) == 1:
            return sympy.Function(literal(args[0], (str,)))
        if name in ("MutableDenseMatrix", "ImmutableDenseMatrix") and len(args) == 1:
            return sympy.Matrix(walk(args[0], depth + 1))
        if name in _SREPR_CALLS:
            return _SREPR_CALLS[name](*[walk(a, depth + 1) for a in args])
        refuse(f"the constructor {name!r}")

    return walk(tree, 0)


def as_sympy(value, field: str = "value"):
    """A sympy object for a value inside the library: text goes through ``read_expression`` (numbers and
    pi only), lists element by element, numbers and numeric arrays through ``sympy.sympify``, and
    anything else through strict ``sympify``, which converts known types and parses nothing."""
    if isinstance(value, str):
        return read_expression(value, field=field)
    if isinstance(value, sympy.Basic):
        return value
    if isinstance(value, list):
        return [as_sympy(v, field) for v in value]
    if getattr(value, "dtype", None) is not None and value.dtype.kind in "biuf":  # a numeric numpy array or scalar
        return sympy.sympify(value)
    return sympy.sympify(value, strict=True)  # strict: never parses text, even inside an unknown object
