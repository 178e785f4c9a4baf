"""The one reader of outside expressions: what it accepts is exact, what it refuses it names, and nothing
it is given ever runs."""

import json
import subprocess
import sys
from fractions import Fraction

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.claims import check_bound
from lyapcert.core.expression_reader import MAX_BITS, ExpressionError, read_expression, read_srepr
from lyapcert.registry import gains_dir
from lyapcert.core.results import Verdict

x = sympy.Symbol("x", real=True)
NAMES = {"x": x}
FUNCTIONS = {"sin": sympy.sin, "sqrt": sympy.sqrt}


def lyapcert(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "lyapcert.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("text", [
    "(x", "f(x)", "x > 1", "[x, x]", "1e400", "1/(x - x)", "zoo*x", "nan + x", "oo*x", "I*x", "x**0.5",
    "floor(x)", "Piecewise((x, x > 0))", "((((2**64)**64)**64)**64)**64", "x.real", "x[0]", "lambda: 1",
    "__import__('os').system('true')", "sin(x, x)", "sin(x=1)", "'text'", "True", "x if x else 1", "(" * 500 + "x" + ")" * 500,
    "+".join(["x"] * 100_000), "2**(1/2)", "0**-1", "",
])
def test_malformed_or_hostile_text_is_refused_by_name(text):
    with pytest.raises(ExpressionError) as info:
        read_expression(text, NAMES, field="EXPR", functions=FUNCTIONS)
    assert info.value.field == "EXPR" and "expected" in str(info.value)


def test_long_sums_and_exact_decimals_are_read_exactly():
    assert read_expression("+".join(["x"] * 3000), NAMES) == 3000 * x
    assert read_expression("0.1 + 2**-3 - pi/2") == sympy.Rational(1, 10) + sympy.Rational(1, 8) - sympy.pi / 2
    assert read_expression("sqrt(x) * sin(pi/6)", NAMES, functions=FUNCTIONS) == sympy.sqrt(x) / 2


_numbers = st.integers(-10**6, 10**6) | st.fractions(max_denominator=1000).map(lambda f: f"({f.numerator}/{f.denominator})")


@st.composite
def arithmetic(draw, depth=0):
    if depth > 3 or draw(st.booleans()):
        return str(draw(_numbers))
    op = draw(st.sampled_from(["+", "-", "*", "/"]))
    return f"({draw(arithmetic(depth + 1))} {op} {draw(arithmetic(depth + 1))})"


def _exact(text):
    """The value by Fraction arithmetic on the same tree (the reader's reference, not its code)."""
    import ast

    def value(node):
        if isinstance(node, ast.Constant):
            return Fraction(node.value)
        if isinstance(node, ast.UnaryOp):
            return -value(node.operand)
        a, b = value(node.left), value(node.right)
        return {ast.Add: a + b, ast.Sub: a - b, ast.Mult: a * b}.get(type(node.op)) if not isinstance(node.op, ast.Div) \
            else (a / b if b else None)

    return value(ast.parse(text, mode="eval").body)


@settings(max_examples=150, deadline=None)
@given(arithmetic())
def test_arithmetic_is_read_exactly_or_refused_for_a_division_by_zero(text):
    try:
        expected = _exact(text)
    except (ZeroDivisionError, TypeError):
        expected = None
    if expected is None:
        with pytest.raises(ExpressionError):
            read_expression(text)
    else:
        got = read_expression(text)
        assert got == sympy.Rational(expected.numerator, expected.denominator)


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=60))
def test_any_text_is_read_or_refused_never_crashes(text):
    try:
        read_expression(text, NAMES, functions=FUNCTIONS)
    except ExpressionError:
        pass


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 8), st.integers(1, 8), st.integers(1, 8))
def test_nested_powers_are_bounded_across_the_nesting(a, b, c):
    text = f"((2**{a * 8})**{b * 8})**{c * 8}"
    bits = a * 8 * b * 8 * c * 8 + 1
    if bits > MAX_BITS:
        with pytest.raises(ExpressionError):
            read_expression(text)
    else:
        assert read_expression(text) == sympy.Integer(2) ** (a * b * c * 512)


def test_saved_identity_certificates_read_back_equal():
    q, y = sympy.symbols("q y", real=True)
    f = sympy.Function("f")
    for expr in [sympy.sin(q) ** 2 + sympy.cos(q) ** 2 - 1, sympy.Rational(-3, 7) * q * y ** -2,
                 sympy.Matrix([[q, 1], [y, sympy.pi]]), sympy.Derivative(f(q), q) - f(q) * sympy.exp(q)]:
        assert read_srepr(sympy.srepr(expr)) == expr
    with pytest.raises(ExpressionError):
        read_srepr("__import__('os').system('true')")
    with pytest.raises(ExpressionError):
        read_srepr("Symbol('x', real=True).__class__")


def test_a_long_saved_certificate_reads_while_a_gain_file_expression_keeps_its_cap():
    """An own arm's identity certificate runs to tens of thousands of terms (paper 002's (40) for three joints:
    27 301); a gain file's expression keeps its caps."""
    qs = sympy.symbols("q1:9000", real=True)
    long_sum = sympy.Add(*[k * q for k, q in enumerate(qs, 2)])
    text = sympy.srepr(long_sum)
    assert read_srepr(text) == long_sum
    with pytest.raises(ExpressionError, match="at most"):
        read_expression(" + ".join(f"{k}*x" for k in range(2, 9000)))


def test_the_function_must_be_real_on_the_whole_box():
    refuted = check_bound("sqrt(x) - 1", {"x": ("-4", "-1")}, below=0)
    assert refuted.verdict is Verdict.REFUTED and sympy.Rational(refuted.witness["point"]["x"]) < 0
    at_zero = check_bound("log(x) - 3", {"x": ("0", "4")}, below=0)
    assert at_zero.verdict is Verdict.REFUTED and at_zero.witness["point"]["x"] == "0"
    assert check_bound("sqrt(x) - 3", {"x": ("0", "4")}, below=0).verdict is Verdict.PROVED
    assert check_bound("log(x) - 3", {"x": ("1", "4")}, below=0).verdict is Verdict.PROVED


def test_an_injection_payload_runs_through_no_entry_point(tmp_path):
    marker = tmp_path / "ran"
    payload = f"__import__('os').system('touch {marker}')"
    results = [
        lyapcert("bound", payload, "--var", "x=0:1", "--below", "1"),
        lyapcert("bound", "x", "--var", f"x=0:{payload}", "--below", "1"),
        lyapcert("bound", "x", "--var", "x=0:1", "--below", payload),
        lyapcert("bound", "--matrix", f"[[{payload}]]", "--var", "x=0:1", "--psd"),
    ]
    source = (gains_dir() / "rigid-position-feedback.refuted.toml").read_text(encoding="utf-8")
    assert "\nlambda = 1\n" in source
    lines = source.replace("\nlambda = 1\n", f'\nlambda = "{payload}"\n').splitlines()
    gain_file = tmp_path / "gains.toml"
    gain_file.write_text("\n".join(lines) + "\n", encoding="utf-8")
    results.append(lyapcert("verify", "rigid-position-feedback", "--gains", str(gain_file)))
    forged = {"format": "lyapcert-result/1", "obligations": [{"id": "R1", "certificates": [
        {"type": "symbolic-identity", "label": "x", "expression": payload}]}]}
    saved = tmp_path / "forged.json"
    saved.write_text(json.dumps(forged), encoding="utf-8")
    results.append(lyapcert("recheck", str(saved)))
    for result in results:
        assert result.returncode in (1, 2) and "Traceback" not in result.stderr, result.stderr
    assert results[0].returncode == 2 and "EXPR" in results[0].stderr
    assert results[4].returncode == 2 and "gains.toml" in results[4].stderr
    assert not marker.exists()
