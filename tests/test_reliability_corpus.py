"""A corpus of hostile inputs, one test each: every command bounds the cost of what it is given, writes only inside
the folder it was asked to, shows text from outside without letting it act, and answers bad input with one line
(exit 2), never a traceback or a hang.

The hostile URDF inputs are covered where the URDF reader is tested, tests/test_arm_input.py: a duplicate
<link> (test_a_name_defined_twice_is_refused), a <mimic> joint (test_a_fixed_joints_zero_axis_limits_and_mimic_mean_
nothing, test_a_joint_that_mimics_a_held_joint_is_held_where_the_mimic_puts_it, test_a_mimic_of_an_unknown_joint_is_
refused), reversed limits (test_reversed_limits_on_a_moving_joint_are_refused_and_a_locked_joints_are_not_read), a
negative mass and a mass of 1e300 (test_an_inertial_no_body_has_is_refused_in_one_line). Only the gain-file route to
a URDF, ``urdf = "/dev/zero"`` in a [model] table, is tested here.
"""

from __future__ import annotations

import os
import subprocess
import sys
import unicodedata
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.registry import gains_dir

ROOT = Path(__file__).resolve().parents[1]
ECF = gains_dir() / "ecf-transform.paper.toml"
ARM3 = ROOT / "examples" / "arm3"
#: long enough for any refusal (each is made before the work), short enough that a hang fails the test
REFUSAL_SECONDS = 120
VDP = ["--f", "[-x2, x1 + (x1**2 - 1)*x2]", "--V", "3/2*x1**2 - x1*x2 + x2**2", "--var", "x1", "--var", "x2"]


def lyapcert(*args, cwd=None, env=None, timeout=REFUSAL_SECONDS):
    try:
        return subprocess.run([sys.executable, "-m", "lyapcert.cli", *map(str, args)], capture_output=True, text=True,
                              cwd=cwd, env=None if env is None else {**os.environ, **env}, timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f"lyapcert {' '.join(map(str, args))} ran past {timeout} s")


def refused(result, *expected: str) -> str:
    """The one line of an input error (exit 2), holding each expected text."""
    assert result.returncode == 2, (result.returncode, result.stdout[-2000:], result.stderr[-2000:])
    assert "Traceback" not in result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lyapcert: error: "), result.stderr
    for text in expected:
        assert text in lines[0], lines[0]
    return lines[0]


def gain_set(tmp_path: Path, name: str, file: str = "g.toml") -> Path:
    """The shipped ecf-transform paper set (six quick obligations) under another name."""
    text = ECF.read_text(encoding="utf-8").replace('name = "paper"', f"name = {name}")
    path = tmp_path / file
    path.write_text(text, encoding="utf-8")
    return path


def _controls(text: str) -> list[str]:
    return [c for c in text if unicodedata.category(c) in ("Cc", "Cf") and c not in "\n\t"]


# ------------------------------------------------------------------------------------------------ paths and text


def test_a_set_name_never_chooses_a_path_outside_the_json_and_html_folders(tmp_path):
    """A gain set named "../../../x" made `check --json DIR` and `--html DIR` write DIR/../../../x.json."""
    work = tmp_path / "a" / "b" / "c"
    work.mkdir(parents=True)
    before = set(tmp_path.rglob("*"))
    gains = gain_set(work, '"../../../x"')
    result = lyapcert("check", "--gains", gains, "--json", "out", "--html", "pages", "--workers", 1, cwd=work,
                      timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    written = set(tmp_path.rglob("*")) - before - {gains}
    outside = [p for p in written if not (p.is_relative_to(work / "out") or p.is_relative_to(work / "pages"))
               and p not in (work / "out", work / "pages")]
    assert outside == []
    assert len(list((work / "out").glob("*.json"))) == 1 and len(list((work / "pages").glob("*.html"))) == 2
    index = (work / "pages" / "index.html").read_text(encoding="utf-8")
    page = next(p.name for p in (work / "pages").glob("*.html") if p.name != "index.html")
    assert f'href="{page}"' in index and "/" not in page


_SAFE_CHARACTERS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-")


@settings(max_examples=200, deadline=None)
@given(names=st.lists(st.text(max_size=40), min_size=1, max_size=8))
def test_file_stems_made_from_names_are_safe_and_unique_also_ignoring_case(names):
    from lyapcert.core.outputs import safe_file_stems

    stems = safe_file_stems(names)
    assert len({s.casefold() for s in stems}) == len(stems)
    assert all(s and set(s) <= _SAFE_CHARACTERS and not s.startswith(".") and len(s) <= 140 for s in stems)


@settings(max_examples=100, deadline=None)
@given(name=st.from_regex(r"[A-Za-z0-9_-][A-Za-z0-9._-]{0,60}", fullmatch=True))
def test_a_name_that_is_already_a_safe_file_name_is_kept(name):
    from lyapcert.core.outputs import safe_file_stems

    assert safe_file_stems([name]) == [name]


def test_control_characters_in_a_set_name_are_escaped_in_junit_html_and_the_terminal(tmp_path):
    """ESC, BEL and a right-to-left override in a set's name made the JUnit XML ill-formed and reached the
    terminal raw."""
    gains = gain_set(tmp_path, r'"evil\u001b[31mRED\u0007\u202e"')
    result = lyapcert("check", "--gains", gains, "--junit", "junit.xml", "--html", "pages", "--workers", 1,
                      cwd=tmp_path, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    assert _controls(result.stdout) == [] and _controls(result.stderr) == []
    assert r"evil\x1b[31mRED\x07\u202e" in result.stdout
    junit = (tmp_path / "junit.xml").read_text(encoding="utf-8")
    suite = ET.fromstring(junit).find("testsuite")  # well-formed: it parses
    assert suite.get("name") == r"ecf-transform.evil\x1b[31mRED\x07\u202e"
    for page in (tmp_path / "pages").glob("*.html"):
        text = page.read_text(encoding="utf-8")
        assert _controls(text) == [] and r"evil\x1b[31mRED\x07\u202e" in text


@settings(max_examples=150, deadline=None)
@given(text=st.text(max_size=60))
def test_any_text_in_a_result_gives_well_formed_junit_and_html_without_controls(text):
    from lyapcert.html_report import report_html
    from lyapcert.junit import junit_xml

    entry = {"id": "O1", "label": text, "verdict": "refuted", "expected": "proved", "message": text,
             "statement": text, "details": {"traceback": text}}
    body = {"proof": "p", "gain_set": {"name": text, "path": text}, "obligations": [entry], "verdict": "refuted"}
    root = ET.fromstring(junit_xml([body], timestamp="2000-01-01T00:00:00", hostname="h"))
    for element in root.iter():
        assert all(_controls(v) == [] for v in element.attrib.values()) and _controls(element.text or "") == []
    assert _controls(report_html(body)) == []


@settings(max_examples=300, deadline=None)
@given(text=st.text())
def test_visible_text_escapes_exactly_the_characters_that_act(text):
    from lyapcert.core.text import visible

    shown = visible(text)
    assert [c for c in shown if unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp")] == []
    if text.isprintable():
        assert shown == text
    kept = visible(text, keep_layout=True)
    assert kept.count("\n") == text.count("\n") and kept.count("\t") == text.count("\t")


def test_the_plugin_reports_an_unreadable_gain_file_without_an_ini_entry_as_a_failing_item(pytester):
    """With no lyapcert_gains entry a gain file that is not valid TOML was skipped in silence."""
    (pytester.path / "mine.toml").write_text('proof = "ecf-transform"\nname = "mine"\n[gains]\nGv = \n',
                                             encoding="utf-8")
    (pytester.path / "notes.toml").write_text("[tool.other]\nbroken = \n", encoding="utf-8")  # not a gain file
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*mine.toml*not a readable TOML file*"])
    assert "Traceback" not in result.stdout.str() and "notes.toml::" not in result.stdout.str()


# ----------------------------------------------------------------------------------------------- hangs and bounds


def test_a_nested_power_in_bound_is_refused_by_its_degree():
    """`bound "((x+1)**64)**64"` ran past 90 s: degree 4096."""
    refused(lyapcert("bound", "((x+1)**64)**64", "--var", "x=-1:1", "--below", 0), "EXPR", "MAX_DEGREE", "4096")


def test_a_nested_power_in_roa_is_refused_by_its_degree():
    refused(lyapcert("roa", "--f", "[-x1, -x2]", "--V", "((x1**2 + x2**2 + 1)**64)**64", "--var", "x1", "--var",
                     "x2", "--runs", 0), "--V", "MAX_DEGREE")


@pytest.mark.parametrize("count", [12, 20])
def test_bound_over_many_variables_is_refused_by_the_variable_count(count):
    """12 to 16 variables ran past 100 s; 20 asked for 26 GiB and ended in a traceback."""
    variables = [a for i in range(count) for a in ("--var", f"x{i}=-1:1")]
    expr = " + ".join(f"x{i}**2" for i in range(count))
    refused(lyapcert("bound", expr, *variables, "--below", count + 1), "--var", "MAX_CLAIM_VARIABLES", str(count))


def test_a_polynomial_whose_bernstein_form_is_too_large_is_refused():
    variables = [a for i in range(9) for a in ("--var", f"x{i}=-1:1")]
    refused(lyapcert("bound", " + ".join(f"x{i}**4" for i in range(9)), *variables, "--below", 10),
            "EXPR", "MAX_BERNSTEIN_COEFFICIENTS", str(5**9))


@settings(max_examples=100, deadline=None)
@given(data=st.data())
def test_the_degree_bound_is_never_below_the_expanded_degree(data):
    from lyapcert.core.expression_cost import degree_bound

    x, y, z = sympy.symbols("x y z", real=True)
    leaf = st.sampled_from([x, y, z, sympy.Integer(2), sympy.Rational(-1, 3), x + 1])
    tree = st.recursive(leaf, lambda inner: st.one_of(
        st.tuples(inner, inner).map(lambda ab: ab[0] + ab[1]),
        st.tuples(inner, inner).map(lambda ab: ab[0] * ab[1]),
        st.tuples(inner, st.integers(0, 4)).map(lambda be: be[0] ** be[1])), max_leaves=8)
    expr = data.draw(tree)
    total, each = degree_bound(expr, [x, y, z])
    poly = sympy.Poly(sympy.expand(expr), x, y, z)
    assert total >= poly.total_degree()
    for s in (x, y, z):
        assert each.get(s, 0) >= poly.degree(s)


def test_roa_runs_are_capped():
    """`roa --runs 10000000` asked numpy for 19.5 TiB and ended in a traceback."""
    refused(lyapcert("roa", *VDP, "--runs", 10_000_000), "--runs", "MAX_RUN_COORDINATES")


@pytest.mark.parametrize("V, found", [("sqrt(x1**2 + x2**2)", "∂V/∂x1 = nan"), ("log(x1**2 + x2**2)", "V = zoo")])
def test_roa_with_a_v_not_smooth_at_the_equilibrium_is_one_line(V, found):
    """V = log(...) ended in a TypeError traceback; sqrt(...) in a reason that blamed f."""
    refused(lyapcert("roa", "--f", "[-x1, -x2]", "--V", V, "--var", "x1", "--var", "x2", "--runs", 0), "--V", found)


@pytest.mark.parametrize("address", ["tcp://h:notaport", "http://h:8786", "foo://h:1"])
def test_a_scheduler_address_of_the_wrong_form_is_refused_before_connecting(address):
    refused(lyapcert("verify", "ecf-transform", "--gains", ECF, "--scheduler", address, "--quiet"),
            "--scheduler", "tcp://HOST:PORT", repr(address))


@settings(max_examples=100, deadline=None)
@given(host=st.from_regex(r"[a-z][a-z0-9.-]{0,20}", fullmatch=True), port=st.integers(1, 65535),
       scheme=st.sampled_from(["tcp", "tls"]), junk=st.from_regex(r"[a-z]{1,6}", fullmatch=True))
def test_scheduler_addresses_are_accepted_exactly_in_the_form_scheme_host_port(host, port, scheme, junk):
    from lyapcert.cli import _scheduler_problem

    assert _scheduler_problem(f"{scheme}://{host}:{port}") is None
    assert _scheduler_problem(f"{scheme}://{host}:{junk}") is not None
    assert _scheduler_problem(f"http://{host}:{port}") is not None


def test_a_cache_whose_key_is_a_directory_is_a_miss_with_the_same_verdicts(tmp_path):
    """A key file replaced by a directory ended the next run in an IsADirectoryError traceback."""
    env = {"LYAPCERT_CACHE_DIR": str(tmp_path / "cache")}
    first = lyapcert("check", "--gains", ECF, "--workers", 1, env=env, timeout=600)
    assert first.returncode == 0, first.stderr[-2000:]
    key = tmp_path / "cache" / "key"
    assert key.is_file()
    key.unlink()
    key.mkdir()
    again = lyapcert("check", "--gains", ECF, "--workers", 1, env=env, timeout=600)
    assert again.returncode == 0 and "Traceback" not in again.stderr, again.stderr[-2000:]
    table = [line for line in first.stdout.splitlines() if line.startswith("ecf-transform")]
    assert table and [line for line in again.stdout.splitlines() if line.startswith("ecf-transform")] == table


@pytest.mark.parametrize("entries, expected", [
    (1000, ["field 'gains.Kp'", "MAX_GAIN_LIST_LENGTH", "length 1000"]),
    (2_000_000, ["'(file)'", "MAX_GAIN_FILE_BYTES"]),  # refused before it is parsed at all
])
def test_a_huge_list_in_a_gain_file_is_refused_at_reading(tmp_path, entries, expected):
    """A 2 000 000-entry Kp took more than 15 minutes and 3.4 GB."""
    text = (ARM3 / "elastic-link-feedback.toml").read_text(encoding="utf-8")
    assert "Kp = [20, 20, 20]" in text
    path = tmp_path / "elastic-link-feedback.toml"
    path.write_text(text.replace("Kp = [20, 20, 20]", "Kp = [" + ", ".join(["20"] * entries) + "]"), encoding="utf-8")
    (tmp_path / "arm3.urdf").write_bytes((ARM3 / "arm3.urdf").read_bytes())
    refused(lyapcert("verify", "elastic-link-feedback", "--gains", path, "--quiet"), *expected)


def test_a_gain_files_urdf_that_is_a_device_is_refused_in_one_line(tmp_path):
    """urdf = "/dev/zero" in a gain file's [model] table was read whole (for its digest) before the build refused
    it: the run never ended."""
    if not Path("/dev/zero").exists():
        pytest.skip("/dev/zero does not exist here")
    text = (ARM3 / "rigid-position-feedback.toml").read_text(encoding="utf-8")
    assert 'urdf = "arm3.urdf"' in text
    path = tmp_path / "rigid-position-feedback.toml"
    path.write_text(text.replace('urdf = "arm3.urdf"', 'urdf = "/dev/zero"'), encoding="utf-8")
    refused(lyapcert("verify", "rigid-position-feedback", "--gains", path, "--quiet"), "/dev/zero",
            "not a regular file")


def test_a_repeated_var_is_refused():
    """The last of two --var x=... was kept in silence."""
    refused(lyapcert("bound", "x", "--var", "x=0:1", "--var", "x=0:2", "--below", 2), "--var", "declared twice")


@pytest.mark.parametrize("command", ["bound", "roa"])
@pytest.mark.parametrize("name, what", [("pi", "a constant"), ("sin", "a function")])
def test_a_variable_named_as_a_constant_or_a_function_is_refused(command, name, what):
    """--var pi=0:1 declared a variable that the expression read as the constant π."""
    if command == "bound":
        result = lyapcert("bound", f"x + {name}", "--var", "x=0:1", "--var", f"{name}=0:1", "--below", 10)
    else:
        result = lyapcert("roa", "--f", "[-x1, -x2]", "--V", "x1**2 + x2**2", "--var", "x1", "--var", name)
    refused(result, "--var", repr(name), what)


@pytest.mark.parametrize("cells", [0, -1])
def test_a_cell_budget_that_is_not_positive_is_refused(cells):
    refused(lyapcert("roa", *VDP, "--max-cells", cells), "--max-cells", str(cells))


def test_a_negative_outside_ball_radius_is_refused():
    refused(lyapcert("bound", "x", "--var", "x=0:1", "--below", 2, "--outside-ball", -1), "--outside-ball", "R > 0")


@pytest.mark.parametrize("command", [["verify", "ecf-transform", "--gains", ECF], ["check", "--gains", ECF]])
def test_the_worker_count_is_capped(command):
    """--workers 1000 started a thousand local worker processes."""
    from lyapcert.core.limits import MAX_WORKERS  # first: where there is no cap, nothing is started

    for count in (MAX_WORKERS + 1, 1000):
        refused(lyapcert(*command, "--workers", count), "--workers", f"from 1 to {MAX_WORKERS}", str(count))
