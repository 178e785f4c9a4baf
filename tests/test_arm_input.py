"""How an arm is read and which arms are accepted: what the URDF format allows is read as it says, what no
physical arm has is refused in one line naming the file, the element and the rule, and no input makes the
reading unbounded. Each case is a defect the reader had; the example-robot-data arms listed load and agree with
Pinocchio (skipped where either is not installed)."""

from __future__ import annotations

import math
from dataclasses import replace
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import parse_gain_text
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import verify
from lyapcert.models import physical_arm, robot_description
from lyapcert.models.chain_recursion import revolute_chain
from lyapcert.models.robot_description import MAX_MOVED_LINKS, MAX_MOVING_JOINTS, dh_description, urdf_description
from lyapcert.models.robot_table import Arm, arm_from_model_table
from lyapcert.models.serial_arm import MAX_POSE_NODES, serial_manipulator
from lyapcert.models.urdf_file import MAX_URDF_BYTES, MAX_URDF_LINKS
from lyapcert.registry import get_proof

ROOT = Path(__file__).resolve().parents[1]
ARM3 = ROOT / "examples" / "arm3"


def _inertial(mass="1", ixx="0.01", iyy="0.01", izz="0.01", ixy="0", ixz="0", iyz="0", xyz="0 0 0.1") -> str:
    return (f'<inertial><mass value="{mass}"/><origin xyz="{xyz}"/>'
            f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial>')


def _joint(name, parent, child, kind="revolute", xyz="0 0 0.3", rpy="0.2 0 0", axis='<axis xyz="0 1 0"/>',
           limit='<limit lower="-2" upper="2" effort="1" velocity="1"/>', extra="") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/>{axis}{limit}{extra}</joint>')


def _two_joint_arm(*, l1=None, l2=None, j1="", j2="", extra="", name="two") -> str:
    """base -j1 (about z)-> l1 -j2 (about y)-> l2, with the inertials, joint parts and extra elements given."""
    return (f'<robot name="{name}"><link name="base"/>'
            + (j1 or _joint("j1", "base", "l1", xyz="0 0 0.1", rpy="0 0 0", axis='<axis xyz="0 0 1"/>'))
            + f'<link name="l1">{l1 if l1 is not None else _inertial()}</link>'
            + (j2 or _joint("j2", "l1", "l2"))
            + f'<link name="l2">{l2 if l2 is not None else _inertial("0.5", "0.004", "0.005", "0.002")}</link>'
            + extra + "</robot>")


def _write(tmp_path, text, name="arm.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _refused(path, expected, **options) -> str:
    with pytest.raises(InputError) as caught:
        urdf_description(path, **options)
    message = str(caught.value)
    assert expected in message, message
    assert str(path) in message and "\n" not in message, message
    return message


# ---------------------------------------------------------------- what the format allows is read as it says


def test_a_fixed_joints_zero_axis_limits_and_mimic_mean_nothing(tmp_path):
    """A vendor's fixed joint may carry <axis xyz="0 0 0"/>, limits in any order and a <mimic>: the format gives
    them no meaning, and the arm is the one without them (it was refused: "the joint axis is zero")."""
    tool = '<link name="tool">' + _inertial("0.2", "0.001", "0.001", "0.001") + "</link>"
    plain = _two_joint_arm(extra=_joint("mount", "l2", "tool", kind="fixed", axis="", limit="") + tool)
    vendor = _two_joint_arm(extra=_joint("mount", "l2", "tool", kind="fixed", axis='<axis xyz="0 0 0"/>',
                                         limit='<limit lower="1" upper="-1" effort="0" velocity="0"/>',
                                         extra='<mimic joint="j1" multiplier="3"/>') + tool)
    reference = urdf_description(_write(tmp_path, plain, "plain.urdf"))
    read = urdf_description(_write(tmp_path, vendor))
    assert read.dof == reference.dof == ("j1", "j2") and read.joint("mount").axis is None
    assert serial_manipulator(read).D == serial_manipulator(reference).D
    assert revolute_chain(read).steps == revolute_chain(reference).steps


def test_a_moving_joints_zero_axis_is_still_refused_naming_the_element(tmp_path):
    path = _write(tmp_path, _two_joint_arm(j2=_joint("j2", "l1", "l2", axis='<axis xyz="0 0 0"/>')))
    _refused(path, "joint 'j2' <axis xyz='0 0 0'>: a revolute joint turns or slides about its axis, which must be "
                   "nonzero")


def test_equal_limits_hold_a_joint_where_they_meet_unless_a_range_is_given(tmp_path):
    """lower = upper leaves a joint one value: it is held there as a lock would hold it, and says so (it read as
    the full circle)."""
    path = _write(tmp_path, _two_joint_arm(j2=_joint("j2", "l1", "l2", limit='<limit lower="0.3" upper="0.3" '
                                                                            'effort="1" velocity="1"/>')))
    held = urdf_description(path)
    locked = urdf_description(path, lock={"j2": "3/10"})
    assert held.dof == locked.dof == ("j1",)
    assert held.joint("j2").locked_at == sympy.Rational(3, 10)
    assert any("'j2'" in note and "held" in note for note in held.notes)
    assert serial_manipulator(held).D == serial_manipulator(locked).D
    moving = arm_from_model_table({"urdf": str(path), "limits": {"j2": ["-1/2", "1/2"]}}, str(tmp_path / "m.toml"))
    assert moving.description.dof == ("j1", "j2") and moving.domain.upper[1] == sympy.Rational(1, 2)


def test_a_chain_whose_joints_are_all_held_says_why_it_has_no_moving_joint(tmp_path):
    limit = '<limit lower="0" upper="0" effort="1" velocity="1"/>'
    path = _write(tmp_path, _two_joint_arm(j1=_joint("j1", "base", "l1", axis='<axis xyz="0 0 1"/>', limit=limit),
                                           j2=_joint("j2", "l1", "l2", limit=limit)))
    _refused(path, "no moving joint between base 'base' and tip 'base' (held by their limits or a <mimic>: j1, j2)")
    _refused(path, "no moving joint between base 'base' and tip 'l2' (held by their limits or a <mimic>: j1, j2)",
             tip="l2")


def test_reversed_limits_on_a_moving_joint_are_refused_and_a_locked_joints_are_not_read(tmp_path):
    path = _write(tmp_path, _two_joint_arm(j2=_joint("j2", "l1", "l2", limit='<limit lower="1" upper="-1" '
                                                                            'effort="1" velocity="1"/>')))
    _refused(path, "joint 'j2' <limit lower='1' upper='-1'>: a moving joint needs lower < upper")
    assert urdf_description(path, lock={"j2": 0}).dof == ("j1",)


def test_elements_without_dynamics_in_vendor_forms_do_not_block_the_arm(tmp_path):
    """A <texture/> without a file, an old-style transmission and <gazebo> blocks: urdf-parser-py refused the
    whole file for them, Pinocchio's reader loads it."""
    visual = ('<visual><geometry><box size="0.1 0.1 0.1"/></geometry><material name="metal"><color rgba="1 1 1 1"/>'
              "<texture/></material></visual>")
    text = _two_joint_arm(l2=_inertial("0.5", "0.004", "0.005", "0.002") + visual, extra=(
        '<transmission name="wrist" type="WristTransmission"><rightActuator name="m" mechanicalReduction="60"/>'
        '</transmission><gazebo reference="l2"><material>Gazebo/Grey</material></gazebo>'
        '<material name="grey"><texture/></material>'))
    read = urdf_description(_write(tmp_path, text))
    plain = urdf_description(_write(tmp_path, _two_joint_arm(), "plain.urdf"))
    assert serial_manipulator(read).D == serial_manipulator(plain).D


def test_a_malformed_file_is_refused_naming_the_element_and_the_rule(tmp_path):
    nameless = _write(tmp_path, '<robot><link name="base"/></robot>')
    _refused(nameless, "Required attribute not set in XML: name")
    _refused(_write(tmp_path, "<robt name='x'/>", "other.urdf"), "the root element is <robt>, expected <robot>")


def test_a_joint_that_mimics_a_held_joint_is_held_where_the_mimic_puts_it(tmp_path):
    """The Panda's second finger mimics the first: locking the first holds both (the second was an unlocked
    branch, or moved on its own); a mimic of a moving joint, or a lock that contradicts it, is refused."""
    fingers = "".join(
        _joint(f"finger{i}", "l2", f"f{i}", kind="prismatic", xyz="0 0 0.1", rpy="0 0 0",
               axis=f'<axis xyz="0 {1 if i == 1 else -1} 0"/>',
               limit='<limit lower="0" upper="0.04" effort="1" velocity="1"/>',
               extra='<mimic joint="finger1" multiplier="1" offset="0.001"/>' if i == 2 else "")
        + f'<link name="f{i}">' + _inertial("0.1", "0.0001", "0.0001", "0.0001") + "</link>" for i in (1, 2))
    path = _write(tmp_path, _two_joint_arm(extra=fingers))
    followed = urdf_description(path, tip="l2", lock={"finger1": "1/100"})
    locked = urdf_description(path, tip="l2", lock={"finger1": "1/100", "finger2": "11/1000"})
    assert followed.dof == ("j1", "j2") and followed.joint("finger2").locked_at == sympy.Rational(11, 1000)
    assert serial_manipulator(followed).D == serial_manipulator(locked).D
    _refused(path, "joint 'finger2' <mimic joint='finger1'>: 'finger2' follows 'finger1', which moves", tip="f1",
             lock={})
    _refused(path, "held at 0, but the <mimic> makes it 1·1/100 + 1/1000 = 11/1000", tip="l2",
             lock={"finger1": "1/100", "finger2": 0})


def test_a_mimic_of_an_unknown_joint_is_refused(tmp_path):
    extra = (_joint("j3", "l2", "l3", extra='<mimic joint="ghost"/>') + '<link name="l3">'
             + _inertial("0.1", "0.0001", "0.0001", "0.0001") + "</link>")
    _refused(_write(tmp_path, _two_joint_arm(extra=extra)), "joint 'j3' <mimic joint='ghost'>: names no joint")


# ---------------------------------------------------------------- only physical arms


@pytest.mark.parametrize("inertial, expected", [
    (_inertial(mass="-1"), "link 'l2' inertial mass: -1 kg is negative"),
    (_inertial(ixx="-0.01", iyy="-0.01", izz="-0.01"), "the tensor is not positive semidefinite"),
    (_inertial(ixx="0.01", iyy="0.01", izz="0.01", ixy="0.02"), "the tensor is not positive semidefinite"),
    (_inertial(ixx="0.001", iyy="0.001", izz="0.01"), "break the triangle inequality"),
    (_inertial(mass="0", ixx="0.01"), "mass 0 with a nonzero inertia tensor is not physical"),
    (_inertial(mass="1e300"), "1e+300 kg is beyond the 10000 kg lyapcert reads"),
    (_inertial(mass="1e-12"), "is below the 1/1000000000 kg lyapcert reads"),
    (_inertial(ixx="1e7", iyy="1e7", izz="1e7"), "ixx = 10000000 kg·m² is beyond the ±1000000 kg·m²"),
    (_inertial(xyz="0 0 1e9"), "link 'l2' inertial origin xyz[2]: 1000000000 m is beyond the ±100 m"),
])
def test_an_inertial_no_body_has_is_refused_in_one_line(tmp_path, inertial, expected):
    """These were read as written: Mm < 0 came out 'proved', and a mass of 1e300 made the conic solver panic."""
    _refused(_write(tmp_path, _two_joint_arm(l2=inertial)), expected)


def test_degenerate_bodies_that_exist_are_read(tmp_path):
    """A point mass (a force-torque sensor's frame), a rod and m = 0 with I = 0 (a massless frame) are physical;
    a link fixed to the base enters neither D nor τg, and is not read."""
    extra = (_joint("sensor_mount", "l2", "sensor", kind="fixed", axis="", limit="")
             + '<link name="sensor">' + _inertial("0.3", "0", "0", "0") + "</link>"
             + _joint("frame_mount", "l2", "frame", kind="fixed", axis="", limit="")
             + '<link name="frame">' + _inertial("0", "0", "0", "0") + "</link>"
             + _joint("pedestal", "base", "plinth", kind="fixed", axis="", limit="")
             + '<link name="plinth">' + _inertial(mass="-5") + "</link>")
    read = urdf_description(_write(tmp_path, _two_joint_arm(l2=_inertial("0.1", "0.001", "0.001", "0"),
                                                             extra=extra)))
    assert read.links["sensor"].inertial.mass == sympy.Rational(3, 10)
    assert read.links["frame"].inertial is None and any("'frame'" in note for note in read.notes)


def test_a_moving_body_without_mass_is_refused(tmp_path):
    """m = 0 and I = 0 on the only link a joint moves made D singular, and `lyapcert arm` ran its cover budget
    out (minutes) on Mm = 0."""
    path = _write(tmp_path, _two_joint_arm(l2=_inertial("0", "0", "0", "0")))
    _refused(path, "link 'l2' (moved by joint 'j2') has no <inertial> with a mass, nor has any link fixed to it")


@pytest.mark.parametrize("tag, duplicate", [
    ("link", '<link name="l2">' + _inertial("100") + "</link>"),
    ("joint", _joint("j2", "l2", "l3") + '<link name="l3">' + _inertial() + "</link>"),
])
def test_a_name_defined_twice_is_refused(tmp_path, tag, duplicate):
    """urdf-parser-py keeps the last of two <link name="l2">: the arm's Mm moved from 0.0058 to 0.85 unseen."""
    _refused(_write(tmp_path, _two_joint_arm(extra=duplicate)),
             f"<{tag} name='{'l2' if tag == 'link' else 'j2'}'> is defined twice; each {tag} name must be unique")


def _dh_row(**changes):
    row = {"a": "0.3", "alpha": "pi/2", "d": "0.1", "theta": 0, "mass": 1, "com": ["-0.15", 0, 0],
           "inertia": [0.001, 0, 0, 0.008, 0, 0.008]}
    return {**row, **changes}


@pytest.mark.parametrize("changes, expected", [
    ({"inertia": [-0.001, 0, 0, -0.008, 0, -0.008]}, r"model.dh\[1\] inertia: the tensor is not positive semidefinite"),
    ({"inertia": [0.001, 0, 0, 0.001, 0, 0.008]}, r"model.dh\[1\] inertia: the principal moments break the triangle"),
    ({"mass": "1e300"}, r"model.dh\[1\] mass: 1e\+300 kg is beyond"),
    ({"a": "1e300"}, r"model.dh\[1\].a: 1e\+300 m is beyond the ±100 m"),
    ({"alpha": 1000}, r"model.dh\[1\].alpha: 1000 rad is beyond the ±100 rad"),
    ({"com": [0, 0, 500]}, r"model.dh\[1\].com\[2\]: 500 m is beyond"),
])
def test_a_dh_row_no_body_has_is_refused_naming_the_row(changes, expected):
    with pytest.raises(InputError, match=expected):
        dh_description([_dh_row(), _dh_row(**changes)], source="arm.toml")


@pytest.mark.parametrize("table, expected", [
    ({"gravity": [0, 0, "-1e300"]}, r"model.gravity\[2\]: -1e\+300 m/s² is beyond the ±1000 m/s²"),
    ({"limits": {"shoulder": ["-1e300", 1]}}, r"model.limits.shoulder\[0\]: -1e\+300 rad is beyond the ±100 rad"),
    ({"lock": {"elbow": "1e300"}}, r"joint 'elbow' held value: 1e\+300 rad is beyond"),
])
def test_absurd_magnitudes_in_the_model_table_are_refused(table, expected):
    with pytest.raises(InputError, match=expected):
        arm_from_model_table({"urdf": "arm3.urdf", **table}, str(ARM3 / "mine.toml"))


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> Path:
    """One directory for the property tests' files (hypothesis runs many examples in one test call)."""
    return tmp_path_factory.mktemp("arm-input")


@settings(max_examples=40, deadline=None)
@given(mass=st.floats(min_value=1e-13, max_value=1e6, allow_nan=False).map(lambda m: float(f"{m:.6g}")))
def test_a_mass_is_read_exactly_when_it_lies_within_the_stated_bounds(scratch, mass):
    path = scratch / "mass.urdf"
    path.write_text(_two_joint_arm(l2=_inertial(mass=repr(mass))))
    exact = sympy.Rational(repr(mass))
    if physical_arm.MIN_MASS <= exact <= physical_arm.MAX_MASS:
        assert urdf_description(path).links["l2"].inertial.mass == exact
    else:
        with pytest.raises(InputError, match="link 'l2' inertial mass"):
            urdf_description(path)


@settings(max_examples=40, deadline=None)
@given(value=st.integers(min_value=-400, max_value=400), part=st.sampled_from(["xyz", "rpy"]))
def test_a_joint_origin_is_read_exactly_when_it_lies_within_the_stated_bounds(scratch, value, part):
    origin = {"xyz": f"0 0 {value}", "rpy": f"{value} 0 0"}[part]
    path = scratch / "origin.urdf"
    path.write_text(_two_joint_arm(j2=_joint("j2", "l1", "l2", **{part: origin})))
    bound = physical_arm.MAX_LENGTH if part == "xyz" else physical_arm.MAX_ANGLE
    if abs(value) <= bound:
        joint = urdf_description(path).joint("j2")
        assert (joint.xyz[2] if part == "xyz" else joint.rpy[0]) == value
    else:
        with pytest.raises(InputError, match=f"joint 'j2' origin {part}"):
            urdf_description(path)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(min_value=-20, max_value=20), min_size=6, max_size=6))
def test_the_inertia_rule_is_that_of_a_mass_distribution(entries):
    """Accepted exactly when Σ = (tr I / 2)·1 − I ⪰ 0 (checked here by eigenvalues in floating point, away from
    the boundary): the tensor of some distribution of mass."""
    ixx, ixy, ixz, iyy, iyz, izz = (sympy.Rational(e, 100) for e in entries)
    inertia = sympy.ImmutableMatrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    second = np.linalg.eigvalsh(np.eye(3) * float(inertia.trace()) / 2 - np.array(inertia.tolist(), float))
    if abs(second).min() < 1e-9 and second.min() > -1e-9:
        return  # on the boundary: floating point does not decide it
    physical = second.min() > 0
    try:
        physical_arm.check_inertial(sympy.Integer(1), inertia, "link 'x' inertial")
        accepted = True
    except InputError:
        accepted = False
    assert accepted == physical


def test_a_proof_whose_premise_d_positive_fails_does_not_prove_its_conclusion(monkeypatch):
    """vobcde-known-robot proved O10 (E → 0) on an arm whose every inertia is negative: its argument needs
    V = ½ĖᵀMnĖ + ½EᵀKpE to bound Ė, which holds only where Mn ≻ 0. The edge refuses such an arm now; with the
    edge bypassed, the argument itself must not apply."""
    proof = get_proof("vobcde-known-robot")
    path = ARM3 / "vobcde-known-robot.toml"
    gains = parse_gain_text(path.read_text(), proof.schema, proof.id, str(path))
    genuine = arm_from_model_table({"urdf": "arm3.urdf", "tip": "forearm"}, str(path))
    negative = {name: robot_description.LinkSpec(name, None if link.inertial is None else
                                                 robot_description.Inertial(link.inertial.mass, link.inertial.com,
                                                                            link.inertial.rpy, -link.inertial.inertia))
                for name, link in genuine.description.links.items()}
    description = replace(genuine.description, links=negative)
    arm = Arm(description, serial_manipulator(description), genuine.domain, genuine.gravity)
    module = __import__(proof.build.__module__, fromlist=["arm_from_model_table"])
    monkeypatch.setattr(module, "arm_from_model_table", lambda table, where: arm)
    result = verify(proof, gains, only={"O10"}).results["O10"]
    assert result.verdict is Verdict.INCONCLUSIVE, result.message
    assert "Mn(q) ≻ 0 at every q" in result.message
    # and the genuine arm still proves it
    monkeypatch.setattr(module, "arm_from_model_table", lambda table, where: genuine)
    assert verify(proof, gains, only={"O10"}).results["O10"].verdict is Verdict.PROVED


def test_the_premise_holds_for_the_papers_arm_and_a_physical_own_arm():
    from lyapcert.models.mechanics import PLANAR_TWO_LINK_PLANTS, planar_two_link
    from lyapcert.papers.vobcde.inertia_premise import inertia_positive_everywhere

    holds, why = inertia_positive_everywhere(planar_two_link().with_values(PLANAR_TWO_LINK_PLANTS["nominal"]))
    assert holds, why
    negative = {**PLANAR_TWO_LINK_PLANTS["nominal"], "m1": "-1/2"}
    assert not inertia_positive_everywhere(planar_two_link().with_values(negative))[0]
    arm = arm_from_model_table({"urdf": "arm3.urdf", "tip": "forearm"}, str(ARM3 / "t.toml"))
    assert inertia_positive_everywhere(arm.model, arm.description)[0]


# ---------------------------------------------------------------- bounded work, one line


@pytest.mark.parametrize("target", ["/dev/zero", "directory"])
def test_a_file_that_is_not_regular_is_refused_before_it_is_read(tmp_path, target):
    """urdf = "/dev/zero" read until memory ran out."""
    path = tmp_path if target == "directory" else Path(target)
    if not path.exists():
        pytest.skip(f"{target} does not exist here")
    _refused(path, "not a regular file (a directory, device or pipe)")
    with pytest.raises(InputError, match="not a regular file"):
        arm_from_model_table({"urdf": str(path)}, str(tmp_path / "mine.toml"))


def test_a_file_larger_than_the_cap_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "huge.urdf"
    with open(path, "wb") as handle:
        handle.truncate(MAX_URDF_BYTES + 1)  # sparse: nothing is written, nothing need be read
    _refused(path, f"holds {MAX_URDF_BYTES + 1} bytes; at most {MAX_URDF_BYTES} are read")


def test_a_file_of_more_links_than_the_cap_is_refused_before_any_kinematics(tmp_path):
    links = "".join(f'<link name="x{i}"/>' for i in range(MAX_URDF_LINKS + 1))
    _refused(_write(tmp_path, f'<robot name="many">{links}</robot>'),
             f"the file holds {MAX_URDF_LINKS + 1} <link> elements; at most {MAX_URDF_LINKS} are read")


def _frames_after_the_tip(count, rpy) -> str:
    parts, parent = [], "l2"
    for i in range(count):
        parts.append(_joint(f"frame{i}", parent, f"f{i}", kind="fixed", xyz="0.01 0 0", rpy=rpy, axis="", limit="")
                     + f'<link name="f{i}">' + _inertial("0.01", "0.00001", "0.00001", "0.00001") + "</link>")
        parent = f"f{i}"
    return "".join(parts)


def test_three_hundred_frames_after_the_tip_are_refused_in_one_line(tmp_path):
    """They held `lyapcert arm` for more than 240 s: every frame a term of D, each a longer expression."""
    _refused(_write(tmp_path, _two_joint_arm(extra=_frames_after_the_tip(300, "0 0 0"))),
             f"the arm moves 302 links; lyapcert models at most {MAX_MOVED_LINKS}")


def test_a_chain_of_rotated_frames_is_refused_before_d_is_assembled(tmp_path):
    """Each roll, pitch or yaw that is not a multiple of π/2 stays symbolic and multiplies the exact pose; a
    dozen such frames took longer than any limit. The size is counted before D is differentiated."""
    description = urdf_description(_write(tmp_path, _two_joint_arm(extra=_frames_after_the_tip(14, "0.1 0.2 0.3"))))
    with pytest.raises(InputError, match=f"link 'f.*': its exact pose is an expression of .* nodes, past the "
                                         f"{MAX_POSE_NODES} lyapcert builds"):
        serial_manipulator(description)


def test_more_moving_joints_than_supported_are_refused_before_any_work(tmp_path):
    parts, parent = [], "base"
    for i in range(MAX_MOVING_JOINTS + 2):
        parts.append(_joint(f"q{i}", parent, f"k{i}", axis='<axis xyz="0 0 1"/>' if i % 2 == 0 else
                            '<axis xyz="0 1 0"/>') + f'<link name="k{i}">' + _inertial() + "</link>")
        parent = f"k{i}"
    path = _write(tmp_path, '<robot name="long"><link name="base"/>' + "".join(parts) + "</robot>")
    _refused(path, f"{MAX_MOVING_JOINTS + 2} joints move between base 'base' and tip 'k8'; lyapcert models at most "
                   f"{MAX_MOVING_JOINTS}")
    assert len(urdf_description(path, lock={"q7": 0, "q8": 0}).dof) == MAX_MOVING_JOINTS


# ---------------------------------------------------------------- example-robot-data arms, against Pinocchio


@pytest.fixture
def robots() -> Path:
    try:
        distribution = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    path = Path(distribution.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    if not path.is_dir():
        pytest.skip(f"the example-robot-data robots are not at {path}")
    return path


def _evaluated(matrix, values) -> np.ndarray:
    """Each entry of ``matrix`` at ``values`` (symbol -> float), every shared subexpression once (lambdify would
    print the expanded trees of a seven-joint arm's D)."""
    done = {}

    def walk(e):
        hit = done.get(id(e))
        if hit is None:
            if e in values:
                value = values[e]
            elif e.is_Number or e.is_NumberSymbol:
                value = float(e)
            elif e.is_Add:
                value = math.fsum(walk(a) for a in e.args)
            elif e.is_Mul:
                value = math.prod(walk(a) for a in e.args)
            elif e.is_Pow:
                value = walk(e.args[0]) ** walk(e.args[1])
            else:
                value = {sympy.cos: math.cos, sympy.sin: math.sin}[e.func](walk(e.args[0]))
            hit = done[id(e)] = (e, value)
        return hit[1]

    return np.array([[walk(matrix[i, j]) for j in range(matrix.cols)] for i in range(matrix.rows)])


def _agrees_with_pinocchio(path, description, samples=3):
    """M(q) of Pinocchio's reader (CRBA, the joints off the arm locked where the description holds them) against
    the exact D(q) and the joint recursion of the same description."""
    pin = pytest.importorskip("pinocchio")
    full = pin.buildModelFromUrdf(str(path))

    def configuration(model, values):
        q = pin.neutral(model)
        for index in range(1, model.njoints):
            joint, value = model.joints[index], values.get(model.names[index], 0.0)
            q[joint.idx_q:joint.idx_q + joint.nq] = [value] if joint.nq == 1 else [math.cos(value), math.sin(value)]
        return q

    held = {j.name: float(j.locked_at) for j in description.joints if j.locked_at is not None}
    locked = [full.getJointId(name) for name in full.names[1:] if name not in description.dof]
    model = pin.buildReducedModel(full, locked, configuration(full, held)) if locked else full
    assert tuple(model.names[1:]) == description.dof
    chain = revolute_chain(description)
    arm = serial_manipulator(description)
    data, rng = model.createData(), np.random.default_rng(20261225)
    for _ in range(samples):
        q = rng.uniform(-math.pi, math.pi, len(description.dof))
        theirs = pin.crba(model, data, configuration(model, dict(zip(description.dof, q))))
        theirs = np.triu(theirs) + np.triu(theirs, 1).T
        for mine in (_evaluated(arm.D, dict(zip(arm.q, q))), chain.kinetic_matrices(q)[0]):
            assert np.max(np.abs(mine - theirs)) <= 1e-9 * np.max(np.abs(theirs)), (q, mine, theirs)


#: arms that were refused, or read with a joint moving that the file holds: (file, options, moving joints). The
#: whole Kinova agrees as well, but its exact D, every origin turning about two axes, takes minutes to build.
NOW_READ = {
    "kinova's last joint (the exact D, with the fixed joints of <axis xyz='0 0 0'> beyond it)":
        ("kinova_description/robots/kinova.urdf", {"base": "j2s6s200_link_5"}, 1),
    "panda (finger 2 mimics finger 1: locking finger 1 holds both)":
        ("panda_description/urdf/panda.urdf", {"lock": {"panda_finger_joint1": 0}}, 7),
    "pr2 right arm (an old-style <transmission>; the other arm, head and grippers locked)":
        ("pr2_description/urdf/pr2.urdf", "r_shoulder_pan_joint:r_wrist_roll_joint", 7),
}


def _arm_of(path, first, last) -> dict:
    """base, tip and a lock of every other moving joint of the subtree: the arm from joint ``first`` to ``last``,
    as a user writes it for a humanoid's or a mobile manipulator's arm."""
    import xml.etree.ElementTree as ET

    joints = {j.get("name"): j for j in ET.parse(path).getroot().findall("joint")}
    base, tip = joints[first].find("parent").get("link"), joints[last].find("child").get("link")
    by_child = {j.find("child").get("link"): j for j in joints.values()}
    chain, link = set(), tip
    while link != base:
        chain.add(by_child[link].get("name"))
        link = by_child[link].find("parent").get("link")
    below, lock, frontier = {}, {}, [base]
    for joint in joints.values():
        below.setdefault(joint.find("parent").get("link"), []).append(joint)
    while frontier:
        for joint in below.get(frontier.pop(), []):
            if joint.get("type") != "fixed" and joint.get("name") not in chain and joint.find("mimic") is None:
                lock[joint.get("name")] = 0
            frontier.append(joint.find("child").get("link"))
    return {"base": base, "tip": tip, "lock": lock}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(NOW_READ))
def test_an_example_robot_data_arm_now_loads_and_agrees_with_pinocchio(robots, case):
    relative, options, moving = NOW_READ[case]
    path = robots / relative
    if not path.exists():
        pytest.skip(f"{relative} is not in this example-robot-data")
    if isinstance(options, str):
        options = _arm_of(path, *options.split(":"))
    description = urdf_description(path, **options)
    assert len(description.dof) == moving
    _agrees_with_pinocchio(path, description)
