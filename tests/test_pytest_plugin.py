"""The pytest plugin on a user's repository: gain files become one test item per obligation."""

import xml.etree.ElementTree as ET

from lyapcert.registry import gains_dir

SHIPPED = "ecf-transform.paper.toml"


def _repository(pytester):
    shipped = (gains_dir() / SHIPPED).read_text(encoding="utf-8")
    pytester.mkdir("gains")
    (pytester.path / "gains" / "good.toml").write_text(shipped.replace('name = "paper"', 'name = "mine"'),
                                                       encoding="utf-8")
    wrong = shipped.replace('name = "paper"', 'name = "wrong"').replace('O5-M = "refuted"', 'O5-M = "proved"')
    (pytester.path / "gains" / "wrong.toml").write_text(wrong, encoding="utf-8")
    (pytester.path / "gains" / "other.toml").write_text("[tool.something]\nx = 1\n", encoding="utf-8")
    pytester.makeini("[pytest]\nlyapcert_gains = gains\n")


def test_gain_files_are_collected_one_item_per_obligation_and_judged(pytester):
    _repository(pytester)
    result = pytester.runpytest_subprocess("-v", "-p", "no:cacheprovider", "--junitxml=junit.xml")
    result.assert_outcomes(passed=11, failed=1)
    result.stdout.fnmatch_lines(["*gains/good.toml::ecf-transform.mine::O5-M PASSED*"])
    result.stdout.fnmatch_lines(["*gains/wrong.toml::ecf-transform.wrong::O5-M FAILED*"])  # in either order
    result.stdout.fnmatch_lines(["*O5-M (1), (40): expected proved, got refuted*", "*witness: *"])
    cases = list(ET.parse(pytester.path / "junit.xml").getroot().iter("testcase"))
    assert len(cases) == 12
    failed = [c for c in cases if c.find("failure") is not None]
    assert [c.attrib["name"] for c in failed] == ["O5-M"] and "expected proved, got refuted" in failed[0].find("failure").text


def test_k_x_and_two_xdist_workers_give_the_same_verdicts(pytester):
    _repository(pytester)
    selected = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-k", "O5")
    selected.assert_outcomes(passed=3, failed=1)  # O5-M and O5-reduced of each set
    # -x stops at the first failure in collection order, so this run keeps the file's order
    stopped = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-p", "no:randomly", "-x", "gains/wrong.toml")
    stopped.assert_outcomes(passed=4, failed=1)  # O6.. never run after the first failure
    shared = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-n", "2")
    shared.assert_outcomes(passed=11, failed=1)


def test_a_bad_gain_file_is_a_collection_error_naming_the_field(pytester):
    pytester.mkdir("gains")
    (pytester.path / "gains" / "bad.toml").write_text('proof = "ecf-transform"\nname = "bad"\n[gains]\nGv = "x +"\n',
                                                      encoding="utf-8")
    pytester.makeini("[pytest]\nlyapcert_gains = gains\n")
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines(["*bad.toml*"])
    assert "Traceback" not in result.stdout.str()
