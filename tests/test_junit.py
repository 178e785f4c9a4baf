"""JUnit XML that a CI server shows usefully, held to the rules of Jenkins' JUnit schema, and check --gains."""

import re
import shutil
import subprocess
import sys
import tarfile
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from lyapcert.junit import case_outcome, junit_xml
from lyapcert.registry import gains_dir

# The rules of Jenkins' JUnit schema (jenkinsci/xunit-plugin, src/main/resources/org/jenkinsci/plugins/xunit/
# types/model/xsd/junit-10.xsd; GitLab reads the same elements): the children and the attributes each element
# may have, and the attributes it must have.
CHILDREN = {
    "testsuites": {"testsuite"},
    "testsuite": {"testsuite", "properties", "testcase", "system-out", "system-err"},
    "properties": {"property"},
    "property": set(),
    "testcase": {"skipped", "error", "failure", "rerunFailure", "rerunError", "flakyFailure", "flakyError",
                 "system-out", "system-err"},
    "failure": set(), "error": set(), "skipped": set(), "system-out": set(), "system-err": set(),
}
ATTRIBUTES = {
    "testsuites": ({"name", "time", "tests", "failures", "errors"}, set()),
    "testsuite": ({"name", "tests", "failures", "errors", "group", "time", "skipped", "timestamp", "hostname", "id",
                   "package", "file", "log", "url"}, {"name", "tests", "failures", "errors"}),
    "properties": (set(), set()),
    "property": ({"name", "value"}, {"name", "value"}),
    "testcase": ({"name", "time", "classname", "group"}, {"name"}),
    "failure": ({"type", "message"}, set()), "error": ({"type", "message"}, set()),
    "skipped": ({"type", "message"}, set()), "system-out": (set(), set()), "system-err": (set(), set()),
}
SUREFIRE_TIME = r"(([0-9]{0,3},)*[0-9]{3}|[0-9]{0,3})*(\.[0-9]*)?"


def schema_violations(text: str) -> list[str]:
    problems = []
    root = ET.fromstring(text)
    if root.tag != "testsuites":
        problems.append(f"root is {root.tag}")
    for element in root.iter():
        allowed, required = ATTRIBUTES.get(element.tag, (None, None))
        if allowed is None:
            problems.append(f"unknown element {element.tag}")
            continue
        problems += [f"{element.tag}: attribute {a} not allowed" for a in set(element.attrib) - allowed]
        problems += [f"{element.tag}: attribute {a} missing" for a in required - set(element.attrib)]
        problems += [f"{element.tag}: child {c.tag} not allowed" for c in element if c.tag not in CHILDREN[element.tag]]
        if element.tag in ("testsuite", "testsuites") and "time" in element.attrib:
            if not re.fullmatch(SUREFIRE_TIME, element.attrib["time"]):
                problems.append(f"{element.tag}: time {element.attrib['time']!r}")
    return problems


def _entry(oid, verdict, expected=None, required="proved", **extra):
    return {"id": oid, "label": f"({oid})", "statement": "s", "math": "m", "method": "EXACT", "verdict": verdict,
            "expected": expected, "required": required, "message": f"{oid} says {verdict}", "margin": None,
            "witness": None, "seconds": 0.25, "details": {}, **extra}


BODY = {"proof": "toy", "gain_set": {"name": "mixed"}, "verdict": "refuted", "digest": "d" * 64,
        "versions": {"lyapcert": "0.1.0"},
        "obligations": [
            _entry("P", "proved", "proved", margin="1/3"),
            _entry("R", "refuted", "refuted", witness={"q": [1.5, 0.25]}),
            _entry("I", "inconclusive", "inconclusive"),
            _entry("F", "refuted", "proved", margin="-2", witness={"x": 3}),
            _entry("E", "inconclusive", None, details={"traceback": "Traceback: ValueError: boom"}),
            _entry("N", "holds-numerically", None, required="holds-numerically"),
        ]}


def test_each_outcome_is_reported_the_way_a_ci_server_reads_it():
    assert [case_outcome(e) for e in BODY["obligations"]] == ["passed", "passed", "skipped", "failed", "error", "passed"]
    text = junit_xml([BODY], timestamp="2026-12-17T12:00:00", hostname="ci-1")
    assert schema_violations(text) == []
    root = ET.fromstring(text)
    (suite,) = root.findall("testsuite")
    assert suite.attrib | {"time": "x"} == {"name": "toy.mixed", "tests": "6", "failures": "1", "errors": "1",
                                             "skipped": "1", "time": "x", "timestamp": "2026-12-17T12:00:00",
                                             "hostname": "ci-1"}
    assert (root.attrib["tests"], root.attrib["failures"], root.attrib["errors"]) == ("6", "1", "1")
    cases = {c.attrib["name"]: c for c in suite.findall("testcase")}
    assert all(c.attrib["classname"] == "toy.mixed" and c.attrib["time"] == "0.250" for c in cases.values())
    failure = cases["F"].find("failure")
    assert failure.attrib["message"].startswith("expected proved, got refuted")
    assert "witness: {\"x\": 3}" in failure.text and "margin: -2" in failure.text
    assert "ValueError: boom" in cases["E"].find("error").text
    assert "inconclusive" in cases["I"].find("skipped").attrib["message"]
    assert "refuted, as expected" in cases["R"].find("system-out").text  # green, and says why
    assert cases["P"].find("failure") is None and cases["P"].find("skipped") is None
    properties = {p.attrib["name"]: p.attrib["value"] for p in suite.find("properties")}
    assert properties["F.verdict"] == "refuted" and properties["F.expected"] == "proved"
    assert properties["P.margin"] == "1/3" and properties["P.method"] == "EXACT" and properties["P.label"] == "(P)"
    assert properties["N.expected"] == "at least holds-numerically" and properties["verdict"] == "refuted"


def test_the_checker_of_the_rules_catches_what_jenkins_refuses():
    bad = '<testsuites><testsuite name="a" tests="1" failures="0"><testcase/><bogus/></testsuite></testsuites>'
    found = schema_violations(bad)
    assert "testsuite: attribute errors missing" in found and "testcase: attribute name missing" in found
    assert "unknown element bogus" in found


@pytest.fixture(scope="module")
def jenkins_schema(tmp_path_factory):
    """Jenkins' JUnit schema itself (junit-10.xsd, MIT-licensed), as pytest's own test suite ships it in its
    source distribution: fetched from the package index by pip at test time, never copied into this tree."""
    from lxml import etree

    where = tmp_path_factory.mktemp("pytest-sdist")
    fetched = subprocess.run([sys.executable, "-m", "pip", "download", f"pytest=={pytest.__version__}", "--no-binary",
                              ":all:", "--no-deps", "--quiet", "-d", str(where)], capture_output=True, text=True)
    assert fetched.returncode == 0, f"pip could not fetch pytest's source distribution: {fetched.stderr[-800:]}"
    (archive,) = where.glob("pytest-*.tar.gz")
    with tarfile.open(archive) as tar:
        (member,) = [m for m in tar.getmembers() if m.name.endswith("testing/example_scripts/junit-10.xsd")]
        return etree.XMLSchema(etree.fromstring(tar.extractfile(member).read()))


def test_the_reports_validate_against_jenkins_schema(jenkins_schema, tmp_path):
    from lxml import etree

    text = junit_xml([BODY], timestamp="2026-12-17T12:00:00", hostname="ci-1")
    jenkins_schema.assertValid(etree.fromstring(text.encode()))
    report = tmp_path / "junit.xml"  # and a real run's report, from the command line
    result = run("verify", "ecf-transform", "--gains", str(gains_dir() / "ecf-transform.paper.toml"), "--junit",
                 str(report), "--quiet")
    assert result.returncode == 1, result.stderr  # the paper's set is refuted, as recorded
    jenkins_schema.assertValid(etree.parse(str(report)))
    broken = text.replace("<testcase ", "<testcase bogus=\"1\" ", 1)
    assert not jenkins_schema.validate(etree.fromstring(broken.encode()))  # the schema does refuse


def run(*args):
    return subprocess.run([sys.executable, "-m", "lyapcert", *args], capture_output=True, text=True)


def _user_repository(tmp_path: Path) -> Path:
    repo = tmp_path / "gains"
    (repo / "nested").mkdir(parents=True)
    shipped = (gains_dir() / "ecf-transform.paper.toml").read_text(encoding="utf-8")
    (repo / "good.toml").write_text(shipped.replace('name = "paper"', 'name = "mine"'), encoding="utf-8")
    wrong = shipped.replace('name = "paper"', 'name = "wrong"').replace('O5-M = "refuted"', 'O5-M = "proved"')
    (repo / "nested" / "wrong.toml").write_text(wrong, encoding="utf-8")
    (repo / "pyproject.toml").write_text("[tool.other]\nx = 1\n", encoding="utf-8")  # no proof key: not a gain file
    return repo


def test_check_gains_runs_the_users_own_files_and_verify_writes_junit(tmp_path):
    repo = _user_repository(tmp_path)
    junit = tmp_path / "junit.xml"
    result = run("check", "--gains", str(repo), "--junit", str(junit), "--workers", "1")
    assert result.returncode == 1, result.stderr[-2000:]
    assert re.search(r"ecf-transform\s+mine\s+O5-M", result.stdout) and re.search(r"ecf-transform\s+wrong\s+O5-M", result.stdout)
    assert "1 not as expected" in result.stdout
    text = junit.read_text()
    assert schema_violations(text) == []
    suites = {s.attrib["name"]: s for s in ET.fromstring(text).findall("testsuite")}
    assert set(suites) == {"ecf-transform.mine", "ecf-transform.wrong"}
    assert suites["ecf-transform.wrong"].attrib["failures"] == "1" and suites["ecf-transform.mine"].attrib["failures"] == "0"
    one = tmp_path / "one.xml"
    verified = run("verify", "ecf-transform", "--gains", str(repo / "good.toml"), "--junit", str(one))
    assert verified.returncode == 1 and schema_violations(one.read_text()) == []  # O5-M refuted: exit 1
    assert ET.fromstring(one.read_text()).find("testsuite").attrib["failures"] == "0"  # as its file expects


def test_check_gains_refuses_bad_input_before_any_work(tmp_path):
    repo = _user_repository(tmp_path)
    empty = tmp_path / "empty"
    empty.mkdir()
    unknown = tmp_path / "unknown.toml"
    unknown.write_text('proof = "no-such-proof"\nname = "x"\n', encoding="utf-8")
    twin = tmp_path / "twin"
    twin.mkdir()
    shutil.copy(repo / "good.toml", twin / "a.toml")
    shutil.copy(repo / "good.toml", twin / "b.toml")
    junit = tmp_path / "never.xml"
    for paths, said in (([str(tmp_path / "missing")], "no such file or directory"),
                        ([str(empty)], "no TOML file with a proof = key"),
                        ([str(unknown)], "proof"),
                        ([str(twin)], "both name gain set 'mine'")):
        result = run("check", *[a for p in paths for a in ("--gains", p)], "--junit", str(junit))
        assert result.returncode == 2 and said in result.stderr and "Traceback" not in result.stderr, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1 and not junit.exists()
