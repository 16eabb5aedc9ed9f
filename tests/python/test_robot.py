import json
import time

import numpy as np
import pytest

import psofnn as pf


def test_version_is_exposed():
    assert pf.__version__.count(".") == 2


@pytest.mark.parametrize("name", ["paper3", "arm7"])
def test_dynamics_match_pinocchio_reference(name, test_data):
    robot = getattr(pf.robots, name)()
    ref = {k: np.asarray(v) for k, v in json.loads((test_data / f"ref_{name}.json").read_text()).items()}
    np.testing.assert_allclose(robot.inverse_dynamics(ref["q"], ref["v"], ref["a"]), ref["tau_rnea"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(robot.mass_matrix(ref["q"]), ref["M"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(robot.gravity_torques(ref["q"]), ref["g"], rtol=1e-9, atol=1e-12)
    cv = robot.nonlinear_effects(ref["q"], ref["v"]) - robot.gravity_torques(ref["q"])
    np.testing.assert_allclose(cv, ref["cv"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(robot.forward_dynamics(ref["q"], ref["v"], ref["tau_aba"]), ref["ddq_aba"], rtol=1e-9, atol=1e-9)
    tips = np.array([robot.link_pose(q, robot.dof) for q in ref["q"]])
    np.testing.assert_allclose(tips, ref["tip"], rtol=1e-9, atol=1e-12)


def test_batch_calls_equal_single_calls():
    robot = pf.robots.arm7()
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, (5, 7)) for _ in range(3))
    batch = robot.inverse_dynamics(q, qd, qdd)
    assert batch.shape == (5, 7)
    for k in range(5):
        np.testing.assert_array_equal(batch[k], robot.inverse_dynamics(q[k], qd[k], qdd[k]))
    assert robot.fk(q).shape == (5, 4, 4)
    assert robot.jacobian(q).shape == (5, 6, 7)
    assert robot.link_positions(q).shape == (5, 7, 3)
    assert robot.mass_matrix(q).shape == (5, 7, 7)
    assert robot.forward_dynamics(q, qd, batch).shape == (5, 7)
    np.testing.assert_allclose(robot.forward_dynamics(q, qd, batch), qdd, rtol=1e-9, atol=1e-9)


def test_jacobian_matches_finite_differences_of_fk():
    robot = pf.robots.paper3()
    q = np.array([0.3, 0.5, -0.7])
    jac = robot.jacobian(q)
    h = 1e-6
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = h
        v = (robot.fk(q + dq)[:3, 3] - robot.fk(q - dq)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(jac[:3, j], v, atol=1e-8)


def test_link_positions_are_the_distal_link_ends():
    robot = pf.robots.paper3()
    p = robot.link_positions(np.zeros(3))
    np.testing.assert_allclose(p, [[0, 0, 0.14], [0.14, 0, 0.14], [0.24, 0, 0.14]], atol=1e-15)


def test_ik_round_trip_and_unreachable_pose():
    robot = pf.robots.paper3()
    qf = np.array([1.0, 0.9, -1.2])
    q = robot.ik(robot.fk(qf), np.array([0.0, 0.3, -0.6]))
    np.testing.assert_allclose(robot.fk(q)[:3, 3], robot.fk(qf)[:3, 3], atol=1e-6)
    far = np.eye(4)
    far[0, 3] = 1.0
    with pytest.raises(RuntimeError, match="no solution within the joint limits"):
        robot.ik(far, np.zeros(3), max_attempts=3)
    with pytest.raises(ValueError, match="pose"):
        robot.ik(2 * np.eye(4), np.zeros(3))


def test_from_dict_accepts_numpy_and_round_trips_through_yaml():
    robot = pf.robots.paper3()
    import yaml

    d = yaml.safe_load(robot.to_yaml())
    d["links"][0]["com"] = np.array(d["links"][0]["com"])
    twin = pf.Robot.from_dict(d)
    q = np.array([0.1, 0.2, 0.3])
    np.testing.assert_array_equal(twin.mass_matrix(q), robot.mass_matrix(q))
    assert twin.is_flexible
    np.testing.assert_array_equal(twin.limits["tau_max"], [5.0, 5.0, 2.0])
    np.testing.assert_array_equal(twin.flexibility["stiffness"], [40.0, 30.0, 8.0])


def test_payload_and_rigid_variants():
    robot = pf.robots.paper3()
    assert not robot.rigid().is_flexible
    q = np.array([0.0, 0.3, -0.6])
    heavier = robot.with_payload(0.1)
    assert np.all(np.abs(heavier.gravity_torques(q)[1:]) > np.abs(robot.gravity_torques(q)[1:]))
    with pytest.raises(ValueError, match="payload mass"):
        robot.with_payload(-1.0)


def test_energy_and_repr():
    robot = pf.robots.arm7()
    q, qd = np.full(7, 0.2), np.full(7, 0.5)
    assert robot.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ robot.mass_matrix(q) @ qd, rel=1e-12)
    assert robot.potential_energy(np.zeros(7)) > 0.0
    assert repr(robot) == "Robot(name='arm7', dof=7, rigid)"
    assert "link7" in robot.describe()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda r: r.fk(np.zeros(2)), "q: expected 3 values per state, got 2"),
        (lambda r: r.fk(np.array([0.0, np.nan, 0.0])), r"q\[1\]: must be finite"),
        (lambda r: r.fk(np.zeros((2, 2, 3))), "dimensions"),
        (lambda r: r.inverse_dynamics(np.zeros(3), np.zeros(3), np.array([0, np.inf, 0])), r"qdd\[1\]"),
        (lambda r: r.inverse_dynamics(np.zeros((2, 3)), np.zeros(3), np.zeros((2, 3))), "qd: must have the same shape"),
        (lambda r: r.kinetic_energy(np.zeros(3), np.zeros(4)), "qd: expected 3 values, got 4"),
        (lambda r: r.link_pose(np.zeros(3), 7), "link index"),
    ],
)
def test_bad_query_inputs_raise_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call(pf.robots.paper3())


LINK = {"a": 0.1, "alpha": 0.0, "d": 0.0, "mass": 1.0, "com": [0, 0, 0], "inertia": np.eye(3) * 1e-3}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"mass": 0.0}, r"links\[0\] \(link1\)\.mass: must be positive"),
        ({"mass": float("nan")}, r"links\[0\] \(link1\)\.mass: must be finite"),
        ({"inertia": [[1e-3, 1e-4, 0], [0, 1e-3, 0], [0, 0, 1e-3]]}, "must be symmetric"),
        ({"inertia": np.diag([1e-3, 1e-3, 3e-3])}, "triangle inequality"),
        ({"q_min": 1.0, "q_max": 0.0}, "q_min: must not exceed q_max"),
        ({"tau_max": -5.0}, "tau_max: must be positive"),
        ({"com": [0, 0]}, "com: must be a list of 3 numbers"),
        ({"colour": "red"}, "colour: unknown key"),
        ({"type": "ball"}, r"links\[0\]\.type: must be one of revolute, prismatic, got 'ball'"),
    ],
)
def test_bad_robot_dicts_name_key_and_link(change, message):
    with pytest.raises(ValueError, match=message):
        pf.Robot.from_dict({"links": [{**LINK, **change}]})


def test_bad_robot_files_and_urdf(tmp_path):
    with pytest.raises(ValueError, match="missing required key"):
        pf.Robot.from_dict({"name": "x"})
    with pytest.raises(ValueError, match="convention"):
        pf.Robot.from_dict({"convention": "other", "links": [LINK]})
    with pytest.raises(ValueError, match="cannot be opened"):
        pf.Robot.from_yaml(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot")
    with pytest.raises(ValueError, match="does not parse"):
        pf.Robot.from_urdf(str(bad), "base", "tip")
    with pytest.raises(ValueError, match="unknown"):
        pf.robots.preset_path("nope")


def test_urdf_import(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        """<robot name="two"><link name="base"/>
<link name="a"><inertial><origin xyz="0.05 0 0"/><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
<link name="b"><inertial><mass value="0.5"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
<link name="tool"/>
<joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="3" velocity="1"/></joint>
<joint name="jb" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="30" velocity="0.5"/></joint>
<joint name="jt" type="fixed"><parent link="b"/><child link="tool"/><origin xyz="0.02 0 0"/></joint>
</robot>"""
    )
    robot = pf.Robot.from_urdf(urdf, "base", "tool")  # a pathlib.Path or a str
    assert robot.dof == 2
    np.testing.assert_allclose(robot.fk(np.array([0.0, 0.1]))[:3, 3], [0.22, 0, 0], atol=1e-15)
    np.testing.assert_array_equal(robot.limits["q_max"], [2.0, 0.2])
    with pytest.raises(ValueError, match="not found"):
        pf.Robot.from_urdf(str(urdf), "base", "nowhere")
    # A gripper finger on link a branches off the chain: left out, and said so.
    text = urdf.read_text().replace("</robot>", """<link name="finger"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="jf" type="fixed"><parent link="a"/><child link="finger"/></joint></robot>""")
    with pytest.warns(pf.ModelWarning, match=r"<string>: 1 link branching off the chain from 'base' to 'tool' "
                                               r"is left out with its mass: 'finger'"):
        branched = pf.Robot.from_urdf_string(text, "base", "tool")
    np.testing.assert_array_equal(branched.mass_matrix([0.3, 0.1]), robot.mass_matrix([0.3, 0.1]))


QUERIES = {"fk": ((4, 4), 1), "link_positions": ((3, 3), 1), "jacobian": ((6, 3), 1), "mass_matrix": ((3, 3), 1),
           "gravity_torques": ((3,), 1), "inverse_dynamics": ((3,), 3), "nonlinear_effects": ((3,), 2),
           "forward_dynamics": ((3,), 3)}


@pytest.mark.parametrize("name", sorted(QUERIES))
def test_batch_queries_of_zero_states_give_empty_arrays(name):
    robot = pf.robots.paper3()
    shape, arguments = QUERIES[name]
    result = getattr(robot, name)(*[np.zeros((0, 3))] * arguments)
    assert result.shape == (0,) + shape
    assert getattr(robot, name)(*[np.zeros((2, 3))] * arguments).shape == (2,) + shape


def one_joint_robot():
    return pf.Robot.from_dict({"name": "pendulum", "links": [{
        "name": "rod", "type": "revolute", "a": 0.3, "alpha": 0.0, "d": 0.0, "theta": 0.0, "mass": 1.0,
        "com": [-0.15, 0, 0], "inertia": [[1e-4, 0, 0], [0, 7.5e-3, 0], [0, 0, 7.5e-3]], "q_min": -3, "q_max": 3,
        "qd_max": 3, "qdd_max": 10, "jerk_max": 100, "tau_max": 10}]})


def test_one_joint_robot_keeps_matrix_shapes():
    robot = one_joint_robot()
    assert robot.mass_matrix([0.2]).shape == (1, 1)
    assert robot.jacobian([0.2]).shape == (6, 1)
    assert robot.link_positions([0.2]).shape == (1, 3)
    assert robot.gravity_torques([0.2]).shape == (1,)
    assert robot.mass_matrix(np.zeros((4, 1))).shape == (4, 1, 1)
    assert robot.jacobian(np.zeros((4, 1))).shape == (4, 6, 1)
    np.testing.assert_allclose(robot.mass_matrix([0.2])[0, 0], 1.0 * 0.15 ** 2 + 7.5e-3, rtol=1e-12)


def test_ctrl_c_stops_a_long_ik_search(interrupt_after):
    robot = pf.robots.paper3()
    far = np.eye(4)
    far[0, 3] = 1.0  # out of reach: every attempt fails
    interrupt_after(0.3)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        robot.ik(far, np.zeros(3), max_attempts=10**6)
    assert time.monotonic() - start < 5.0


def test_error_messages_with_bytes_that_are_not_utf8(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_bytes(b"name: x\n\xff\xfe: 1\n")
    with pytest.raises(ValueError, match=r"\\xff\\xfe: unknown key"):
        pf.Robot.from_yaml(str(path))


def test_with_flexibility_and_with_limits_replace_what_they_name_and_check_it():
    robot = pf.robots.paper3()
    flexible = robot.rigid().with_flexibility(stiffness=[40.0, 30.0, 0.0], damping=0.01, rotor_inertia=0.01)
    assert list(flexible.flexibility["stiffness"]) == [40.0, 30.0, 0.0] and flexible.is_flexible
    assert list(flexible.flexibility["damping"]) == [0.01] * 3
    limited = robot.with_limits(qdd_max=10.0, jerk_max=[100.0, 200.0, 300.0])
    assert list(limited.limits["jerk_max"]) == [100.0, 200.0, 300.0] and list(limited.limits["qdd_max"]) == [10.0] * 3
    np.testing.assert_array_equal(limited.limits["tau_max"], robot.limits["tau_max"])  # the rest stays
    with pytest.raises(TypeError, match="unexpected keyword argument 'stifness' \\(known: stiffness, damping"):
        robot.with_flexibility(stifness=1.0)
    with pytest.raises(ValueError, match=r"links\[1\].*stiffness.*must be >= 0"):
        robot.with_flexibility(stiffness=[40.0, -1.0, 8.0])
    with pytest.raises(ValueError, match="rotor_inertia"):
        robot.rigid().with_flexibility(stiffness=10.0)
    with pytest.raises(ValueError, match="q_min: must not exceed q_max"):
        robot.with_limits(q_min=1.0, q_max=0.0)
    with pytest.raises(ValueError, match="jerk_max"):
        robot.with_limits(jerk_max=[1.0, 2.0])
