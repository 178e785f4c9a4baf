"""A serial arm from a URDF file or a DH table: its exact model agrees with Pinocchio, and bad descriptions are
refused with one line naming what is wrong."""

from pathlib import Path

import numpy as np
import pytest
import sympy

from lyapcert.core.errors import InputError
from lyapcert.models.robot_description import dh_description, urdf_description
from lyapcert.models.serial_arm import serial_manipulator

pin = pytest.importorskip("pinocchio")

ROOT = Path(__file__).resolve().parent.parent
ARM3 = ROOT / "examples" / "arm3" / "arm3.urdf"
RELATIVE = 1e-9  # the bar for M, g, ∂g/∂q and C(q, q̇)q̇ against Pinocchio


def _configuration(model, q):
    """Pinocchio's configuration vector: (cos, sin) for a continuous joint, the angle otherwise."""
    return np.concatenate([[np.cos(x), np.sin(x)] if joint.nq == 2 else [x] for joint, x in zip(model.joints[1:], q)])


def _ours(arm, coriolis):
    q, v = list(arm.q), list(arm.qdot)
    if coriolis is None:  # the model's own C(q, q̇) (Christoffel symbols of D), times q̇
        product = sympy.lambdify(q + v, arm.C * sympy.Matrix(v), "numpy")
        coriolis = lambda qq, vv: product(*qq, *vv)  # noqa: E731
    return (sympy.lambdify(q, arm.D, "numpy"), sympy.lambdify(q, arm.tau_g, "numpy"),
            sympy.lambdify(q, arm.gravity_jacobian, "numpy"), coriolis)


def _christoffel_product_by_complex_step(arm):
    """C(q, q̇)q̇ = Σ_ij (∂D_kj/∂q_i − ½ ∂D_ij/∂q_k) q̇_i q̇_j from the model's D, each derivative by a complex step
    (exact to rounding for the analytic entries of D): for six joints, the symbolic Christoffel sums take minutes."""
    D = sympy.lambdify(list(arm.q), arm.D, "numpy")
    step = 1e-30

    def product(q, v):
        dD = np.array([np.imag(np.array(D(*(q + 1j * step * np.eye(arm.n)[i])), complex)) / step for i in range(arm.n)])
        first = np.einsum("ikj,i,j->k", dD, v, v)
        second = np.einsum("kij,i,j->k", dD, v, v)
        return first - second / 2

    return product


def _theirs(model, q, v):
    data = model.createData()
    cfg = _configuration(model, q)
    M = pin.crba(model, data, cfg)
    M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
    g = pin.computeGeneralizedGravity(model, data, cfg).copy()
    dg = pin.computeGeneralizedGravityDerivatives(model, data, cfg).copy()
    return M, g, dg, pin.nonLinearEffects(model, data, cfg, v) - g


def _worst_relative_error(arm, model, *, samples=12, seed=20261221, coriolis=None):
    ours = _ours(arm, coriolis)
    rng = np.random.default_rng(seed)
    worst = {}
    for _ in range(samples):
        q, v = rng.uniform(-np.pi, np.pi, arm.n), rng.uniform(-2, 2, arm.n)
        values = (np.array(ours[0](*q), float), np.array(ours[1](*q), float).ravel(), np.array(ours[2](*q), float),
                  np.array(ours[3](q, v), float).ravel())
        for name, mine, theirs in zip(("M", "g", "dg/dq", "C qdot"), values, _theirs(model, q, v)):
            error = np.max(np.abs(mine - theirs)) / np.max(np.abs(theirs))
            worst[name] = max(worst.get(name, 0.0), error)
    return worst


def test_the_example_urdf_arm_agrees_with_pinocchio():
    description = urdf_description(ARM3)
    assert (description.base, description.tip) == ("world", "forearm")
    assert description.dof == ("yaw", "shoulder", "elbow")
    assert description.joint_domain("yaw") == (0, 2 * sympy.pi)  # continuous: the full circle
    assert description.joint_domain("shoulder") == (sympy.Rational(-5, 2), sympy.Rational(5, 2))  # the file's limits
    assert any("'tool'" in note for note in description.notes)
    arm = serial_manipulator(description)
    assert arm.n == 3 and all(e.is_number for e in arm.D.subs({q: 0 for q in arm.q}))
    model = pin.buildModelFromUrdf(str(ARM3))
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    worst = _worst_relative_error(arm, model)
    assert all(error < RELATIVE for error in worst.values()), worst


def test_numbers_are_the_decimals_written_in_the_file():
    description = urdf_description(ARM3)
    assert description.joint("shoulder").rpy == (sympy.Rational(1, 10), 0, 0)
    assert description.links["forearm"].inertial.inertia[1, 2] == sympy.Rational(3, 10000)
    assert description.joint("tool_mount").rpy[1] == sympy.Rational("1.5707963267949")


def test_a_locked_joint_is_held_at_its_value_as_pinocchio_reduces_it():
    description = urdf_description(ARM3, lock={"elbow": "1/2"})
    assert description.dof == ("yaw", "shoulder")
    arm = serial_manipulator(description)
    full = pin.buildModelFromUrdf(str(ARM3))
    full.gravity.linear = np.array([0.0, 0.0, -9.81])
    reference = _configuration(full, [0.0, 0.0, 0.5])
    reduced = pin.buildReducedModel(full, [full.getJointId("elbow")], reference)
    worst = _worst_relative_error(arm, reduced)
    assert all(error < RELATIVE for error in worst.values()), worst


def _dh_rows():
    return [
        {"a": 0, "alpha": "pi/2", "d": "0.3", "theta": 0, "mass": 2, "com": [0, "-0.1", 0],
         "inertia": [0.02, 0, 0, 0.01, 0, 0.02]},
        {"a": "0.4", "alpha": 0, "d": 0, "theta": "pi/6", "mass": "1.5", "com": ["-0.2", 0, "0.01"],
         "inertia": [[0.002, 0.0001, 0], [0.0001, 0.02, 0], [0, 0, 0.021]]},
        {"a": "0.3", "alpha": 0, "d": 0, "mass": 1, "com": ["-0.15", 0, 0], "inertia": [0.001, 0, 0, 0.008, 0, 0.008]},
    ]


def _pinocchio_dh(rows):
    """The same arm built through Pinocchio's own API: joint i turns about z of DH frame i − 1, and link i's
    inertia sits in DH frame i = Rz(θ) Tz(d) Tx(a) Rx(α) of the joint frame."""
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for index, row in enumerate(rows):
        a, alpha, d, theta = (float(sympy.sympify(str(row.get(k, 0)))) for k in ("a", "alpha", "d", "theta"))
        joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{index + 1}")
        to_link = (pin.SE3(pin.utils.rotate("z", theta), np.zeros(3)) * pin.SE3(np.eye(3), np.array([0, 0, d]))
                   * pin.SE3(np.eye(3), np.array([a, 0, 0])) * pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3)))
        inertia = np.array(row["inertia"], dtype=float)
        if inertia.shape == (6,):
            ixx, ixy, ixz, iyy, iyz, izz = inertia
            inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        com = np.array([float(sympy.sympify(str(c))) for c in row["com"]])
        model.appendBodyToJoint(joint, pin.Inertia(float(sympy.sympify(str(row["mass"]))), com, inertia), to_link)
        parent, placement = joint, to_link
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    return model


def test_a_dh_table_arm_agrees_with_pinocchio_built_from_the_same_table():
    rows = _dh_rows()
    description = dh_description(rows, source="arm.toml")
    assert description.dof == ("joint1", "joint2", "joint3")
    worst = _worst_relative_error(serial_manipulator(description), _pinocchio_dh(rows))
    assert all(error < RELATIVE for error in worst.values()), worst


@pytest.mark.slow
def test_a_six_joint_ur5_agrees_with_pinocchio(ur5_urdf):
    path = ur5_urdf
    arm = serial_manipulator(urdf_description(path))
    model = pin.buildModelFromUrdf(str(path))
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    assert arm.n == 6 == model.nq
    worst = _worst_relative_error(arm, model, samples=6, coriolis=_christoffel_product_by_complex_step(arm))
    assert all(error < RELATIVE for error in worst.values()), worst


BAD = {
    "malformed": ("<robot name='x'><link name='a'>", "not a valid URDF"),
    "closed chain": ("""<robot name='x'><link name='a'/><link name='b'/><link name='c'/>
        <joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint>
        <joint name='j2' type='revolute'><parent link='a'/><child link='c'/><axis xyz='0 0 1'/></joint>
        <joint name='j3' type='revolute'><parent link='c'/><child link='b'/><axis xyz='0 0 1'/></joint></robot>""",
                     "two parent joints"),
    "floating base": ("""<robot name='x'><link name='a'/><link name='b'><inertial><mass value='1'/>
        <inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link>
        <joint name='free' type='floating'><parent link='a'/><child link='b'/></joint></robot>""",
                      "joint 'free': a floating joint"),
    "missing inertial": ("""<robot name='x'><link name='a'/><link name='b'/>
        <joint name='j1' type='continuous'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint></robot>""",
                         "link 'b' (moved by joint 'j1') has no <inertial>"),
    "unknown link": ("""<robot name='x'><link name='a'/>
        <joint name='j1' type='continuous'><parent link='a'/><child link='ghost'/><axis xyz='0 0 1'/></joint></robot>""",
                     "names link 'ghost'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf_is_refused_with_one_line_naming_it(tmp_path, case):
    text, expected = BAD[case]
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        urdf_description(path)
    message = str(caught.value)
    assert expected in message and str(path) in message and "\n" not in message


@pytest.mark.parametrize("options, expected", [
    ({"base": "nowhere"}, "base link 'nowhere' is not a link"),
    ({"tip": "nowhere"}, "tip link 'nowhere' is not a link"),
    ({"lock": {"wrist": 0}}, "lock: unknown joint 'wrist'"),
    ({"lock": {"tool_mount": 0}}, "joint 'tool_mount' is fixed, not a moving joint"),
    ({"base": "upper_arm", "tip": "turret"}, "tip link 'turret' is not below base link 'upper_arm'"),
])
def test_unknown_names_in_the_model_table_are_refused(options, expected):
    with pytest.raises(InputError, match=expected):
        urdf_description(ARM3, **options)


def test_a_branch_that_moves_must_be_locked(tmp_path):
    fingers = "".join(f"""
  <joint name="{side}" type="revolute"><parent link="forearm"/><child link="{side}_link"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
  <link name="{side}_link"><inertial><mass value="0.1"/>
    <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>""" for side in ("left", "right"))
    text = ARM3.read_text().replace("</robot>", fingers + "\n</robot>")
    path = tmp_path / "gripper.urdf"
    path.write_text(text)
    with pytest.raises(InputError, match="the arm branches at link 'forearm'"):
        urdf_description(path)
    with pytest.raises(InputError, match="joint 'right' .* moves a branch off the world→left_link chain; lock it"):
        urdf_description(path, tip="left_link")
    assert urdf_description(path, tip="left_link", lock={"right": 0}).dof == ("yaw", "shoulder", "elbow", "left")
    locked = urdf_description(path, lock={"left": "1/4", "right": "1/4"})
    assert locked.dof == ("yaw", "shoulder", "elbow") and locked.tip == "forearm"


def test_bad_dh_rows_are_refused_naming_the_row_and_field():
    rows = _dh_rows()
    rows[1] = {**rows[1], "mass": -1}
    with pytest.raises(InputError, match=r"arm.toml: model.dh\[1\].mass: expected a positive number"):
        dh_description(rows, source="arm.toml")
    with pytest.raises(InputError, match=r"model.dh\[0\]: missing field 'com'"):
        dh_description([{k: v for k, v in _dh_rows()[0].items() if k != "com"}], source="arm.toml")
    with pytest.raises(InputError, match=r"model.dh\[0\].a"):
        dh_description([{**_dh_rows()[0], "a": "__import__('os')"}], source="arm.toml")
