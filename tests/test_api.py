"""The public Python API: load_gains, verify and Report, with NumPy values accepted exactly."""

import json

import numpy as np
import pytest
import sympy

import lyapcert
from lyapcert.core.errors import GainFileError, InputError
from lyapcert.registry import gains_dir

PAPER = gains_dir() / "ecf-transform.paper.toml"


def _document():
    import tomllib

    return tomllib.loads(PAPER.read_text(encoding="utf-8"))


def test_numpy_values_are_read_exactly_from_their_decimal_text():
    document = _document()
    document["gains"]["Gv"] = np.float64(7.25)
    document["gains"]["G3o"] = np.float32(0.05)
    document["gains"]["Gd"] = np.int64(12)
    document["region"]["W"] = np.array(3)  # a 0-d array is a scalar
    gains = lyapcert.load_gains(document)
    assert gains["gains.Gv"] == sympy.Rational(29, 4)
    assert gains["gains.G3o"] == sympy.Rational(1, 20)  # as written, not float32's binary value
    assert gains["gains.Gd"] == 12 and gains["region.W"] == 3
    bad = _document()
    bad["gains"]["Gv"] = np.float64("nan")
    with pytest.raises(GainFileError, match="gains.Gv"):
        lyapcert.load_gains(bad)
    complex_value = _document()
    complex_value["gains"]["Gv"] = np.complex128(1j)
    with pytest.raises(GainFileError, match="gains.Gv"):
        lyapcert.load_gains(complex_value)


def test_numpy_arrays_for_matrix_gains():
    from lyapcert.api import _plain

    assert _plain({"Kp": np.array([[10.5, 0], [0, 10]]), "qd": np.array([0.1, 0.2], dtype=np.float32),
                   "n": [np.int32(2), np.bool_(True)]}, "") == {
        "Kp": [[10.5, 0.0], [0.0, 10.0]], "qd": [0.1, 0.2], "n": [2, True]}


def test_verify_from_a_path_a_dict_and_a_gain_set_give_one_report():
    by_path = lyapcert.verify("ecf-transform", PAPER)
    assert isinstance(by_path, lyapcert.Report) and by_path.verdict is lyapcert.Verdict.REFUTED
    assert [o["id"] for o in by_path.obligations if o["verdict"] == "refuted"] == ["O5-M"]
    assert by_path.exit_status == 1
    by_dict = lyapcert.verify("ecf-transform", _document(), only=["O5-M"])
    assert {o["id"] for o in by_dict.obligations} >= {"O5-M"}
    assert next(o for o in by_dict.obligations if o["id"] == "O5-M")["witness"] == next(
        o for o in by_path.obligations if o["id"] == "O5-M")["witness"]
    body = json.loads(by_path.to_json())
    assert body["digest"] and body["verdict"] == "refuted"
    assert "O5-M" in by_path.table() and "refuted" in by_path.table()
    html = by_path._repr_html_()
    assert html.count("<tr>") == 1 + len(by_path.obligations) and "O5-M" in html
    assert repr(by_path) == "<lyapcert.Report ecf-transform.paper: refuted>"


def test_bad_arguments_name_what_was_expected():
    with pytest.raises(InputError, match="only: unknown obligation"):
        lyapcert.verify("ecf-transform", PAPER, only=["O99"])
    with pytest.raises(InputError, match="expected a path, a dict or a GainSet"):
        lyapcert.load_gains(42)
    with pytest.raises(GainFileError, match="no such file"):
        lyapcert.load_gains("no/such/file.toml")
    with pytest.raises(InputError, match="unknown proof"):
        lyapcert.verify("no-such-proof", PAPER)


def test_the_api_is_documented_in_numpy_style_and_typed():
    import importlib.resources

    for function in (lyapcert.verify, lyapcert.load_gains, lyapcert.synthesize, lyapcert.simulate):
        doc = function.__doc__ or ""
        assert "Parameters" in doc or "Returns" in doc, function.__name__
        assert "Examples\n    --------" in doc and ">>> import lyapcert" in doc, function.__name__
    assert importlib.resources.files("lyapcert").joinpath("py.typed").is_file()
