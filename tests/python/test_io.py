"""The io layer seen from Python: option dicts with numpy values, saved plans, hostile files."""
import os
import pathlib
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest
import yaml

import psofnn as pf

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
Q0, QF = [0.0, 0.3, -0.6], [1.0, 0.9, -1.2]


def robot():
    return pf.Robot.from_yaml(str(ROOT / "data" / "paper3.yaml"))


def loop(**options):
    r = robot()
    return pf.ControlLoop(r, pf.QuinticTrajectory(Q0, QF, 1.5), pf.Pid(r, kp=40, kd=1), **options)


def test_option_dicts_accept_numpy_scalars_and_arrays():
    plain = loop(plant={"payload": 0.1, "viscous_friction": [0.01, 0.02, 0.03]}, period=1e-3, steps=10,
                 sensors={"seed": 4, "noise": 1e-5}).run()
    numpy = loop(plant={"payload": np.float64(0.1), "viscous_friction": np.array([0.01, 0.02, 0.03])},
                 period=np.float64(1e-3), steps=np.int64(10),
                 sensors={"seed": np.uint32(4), "noise": np.float64(1e-5)}).run()
    assert numpy.size == 10
    assert np.array_equal(plain.q, numpy.q) and np.array_equal(plain.tau, numpy.tau)


def test_option_dict_errors_name_the_key():
    with pytest.raises(ValueError, match=r"plant\.payload: a value of type object is not a number"):
        loop(plant={"payload": object()})
    with pytest.raises(ValueError, match=r"steps: must be an integer, got 2.5"):
        loop(steps=np.float64(2.5))
    with pytest.raises(ValueError, match=r"plant: keys must be strings"):
        loop(plant={1: 2})
    with pytest.raises(ValueError, match=r"sensors\.noise: must be a scalar, got a list"):
        loop(sensors={"noise": [1, 2]})


def test_robot_dict_with_numpy_values_equals_the_file():
    spec = yaml.safe_load((ROOT / "data" / "paper3.yaml").read_text())
    for link in spec["links"]:
        link["inertia"] = np.array(link["inertia"], dtype=float)
        link["mass"] = np.float64(link["mass"])
    from_dict = pf.Robot.from_dict(spec)
    assert np.array_equal(from_dict.mass_matrix([0.1, 0.2, 0.3]), robot().mass_matrix([0.1, 0.2, 0.3]))


def test_duplicate_keys_are_rejected_everywhere(tmp_path):
    text = (ROOT / "data" / "paper3.yaml").read_text().replace("mass:", "mass: 1.0\n    mass:", 1)
    with pytest.raises(ValueError, match=r"links\[0\]\.mass: duplicate key"):
        pf.Robot.from_yaml_string(text)


def test_saved_plan_stores_its_method_under_its_keys(tmp_path):
    options = pf.PlannerOptions(method="pid", reference="bspline", particles=4, iterations=2, threads=1)
    plan = pf.Planner(robot(), options).plan(Q0, QF, 1.5, 0.2)
    assert plan.method == "pid+bspline"
    path = tmp_path / "plan.yaml"
    plan.save(str(path))
    text = path.read_text()
    meta = yaml.safe_load(text)["plan"]
    assert [s["name"] for s in meta.pop("tuning_scenarios")] == ["nominal"]
    assert meta == {"controller": "pid", "reference": "bspline", "tuned": True}
    assert pf.Plan.load(str(path)).method == "pid+bspline"
    for parts, match in (({"controller": "lqr"}, r"plan\.controller: must be one of"),
                         ({"controller": "fnn", "reference": "zvd"},
                          r"plan\.reference: 'zvd' is only tracked by controller pid, got controller 'fnn'"),
                         ({"tuned": "false"}, r"plan\.tuned: false is only available"),
                         ({"tuned": "maybe"}, r"plan\.tuned: must be true or false")):
        changed = text
        for key, value in parts.items():
            changed = re.sub(rf"(?m)^  {key}: .*$", f"  {key}: {value}", changed)
        path.write_text(changed)
        with pytest.raises(ValueError, match=match):
            pf.Plan.load(str(path))


def without_tuning_scenarios(text):
    """A plan's text without the scenarios it was tuned on, as a hand-written loop config is."""
    return re.sub(r"(?m)^  tuning_scenarios:\n(    - .*\n)+", "", text)


def test_a_loop_config_without_plan_reads_its_method_from_its_parts(tmp_path):
    planner = pf.Planner(robot(), pf.PlannerOptions(method="pid", reference="bspline", particles=4, iterations=1,
                                                    threads=1))
    text = without_tuning_scenarios(planner.plan(Q0, QF, 1.5, 0.2).to_yaml())
    parts = "plan:\n  controller: pid\n  reference: bspline\n  tuned: true\n"
    assert parts in text
    path = tmp_path / "plan.yaml"
    # Without `plan:` the method follows from the controller and the reference (untuned: the fnn preset).
    path.write_text(text.replace(parts, ""))
    assert pf.Plan.load(str(path)).method == "pid+bspline"
    fnn = without_tuning_scenarios(pf.Planner(robot(), method="fnn").plan(Q0, QF, 1.5, 0.2).to_yaml())
    path.write_text(fnn.replace("plan:\n  controller: fnn\n  reference: quintic\n  tuned: false\n", ""))
    assert "plan:" not in path.read_text() and pf.Plan.load(str(path)).method == "fnn"


def test_plan_with_a_newline_in_the_robot_name_reads_back(tmp_path):
    spec = yaml.safe_load((ROOT / "data" / "paper3.yaml").read_text())
    spec["name"] = "arm\nwith: a newline"
    planner = pf.Planner(pf.Robot.from_dict(spec), pf.PlannerOptions(method="pid", particles=4, iterations=1, threads=1))
    plan = planner.plan(Q0, QF, 1.5, 0.2)
    path = tmp_path / "plan.yaml"
    plan.save(str(path))
    back = pf.Plan.load(str(path))
    assert back.robot.name == "arm\nwith: a newline"
    assert np.array_equal(back.simulate().q, plan.simulate().q)


@pytest.mark.parametrize("make", ["fifo", "chardev", "directory", "nul"])
def test_paths_that_are_not_regular_files_are_rejected(tmp_path, make):
    if make == "fifo":
        path = tmp_path / "robot.yaml"
        os.mkfifo(path)
        path, what = str(path), "a FIFO"
    elif make == "chardev":
        path, what = "/dev/zero", "a character device"
    elif make == "directory":
        path, what = str(tmp_path), "a directory"
    else:
        path, what = str(ROOT / "data" / "paper3.yaml") + "\0.txt", "NUL byte"
    for read in (pf.Robot.from_yaml, pf.ControlLoop.from_yaml, pf.Plan.load,
                 lambda p: pf.Robot.from_urdf(p, "base", "tip")):
        with pytest.raises(ValueError, match=what):
            read(path)


def test_non_utf8_bytes_in_a_file_give_a_readable_error(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_bytes((ROOT / "data" / "paper3.yaml").read_bytes().replace(b"type: revolute", b"type: rev\xff\xfe", 1))
    with pytest.raises(ValueError, match=r"links\[0\]\.type: .*rev\\xff\\xfe"):
        pf.Robot.from_yaml(str(path))


def test_file_functions_take_a_pathlib_path(tmp_path, control_config, psofnn_rt):
    robot = pf.Robot.from_yaml(ROOT / "data" / "paper3.yaml")
    assert robot.dof == 3
    plan = pf.Planner(robot, method="pid", particles=2, iterations=1, threads=1).plan(Q0, QF, 1.5, 0.1)
    path = tmp_path / "plan.yaml"
    plan.save(path)
    loaded = pf.Plan.load(path)
    assert loaded.to_yaml() == plan.to_yaml()
    log = pf.ControlLoop.from_yaml(path).run()
    log.to_csv(tmp_path / "log.csv")
    assert pf.LoopLog.from_csv(tmp_path / "log.csv").size == log.size
    cases = tmp_path / "cases.yaml"
    cases.write_text(pf.perturbations_to_yaml([pf.ScenarioPerturbation(name="heavy", payload=0.3)]))
    assert [c.name for c in pf.load_perturbations(cases, 3)] == ["heavy"]
    with pytest.raises(TypeError):
        pf.Robot.from_yaml(3)
    done = subprocess.run([str(psofnn_rt), "--version"], capture_output=True, text=True, check=False)
    assert done.returncode == 0 and done.stdout.strip() == f"psofnn_rt {pf.__version__}"
    done = subprocess.run([sys.executable, "-m", "psofnn.cli", "--version"], capture_output=True, text=True,
                          check=False)
    assert done.returncode == 0 and done.stdout.strip() == f"psofnn {pf.__version__}"


# ---- a URDF arm through the pipeline ------------------------------------------------------------

IIWA = ROOT / "tests" / "data" / "urdf" / "iiwa14_like_flex.yaml"
IIWA_MOVE = {"q_start": (0.0,) * 7, "q_goal": (0.3, -0.2, 0.25, 0.3, -0.2, 0.3, 0.2), "duration": 1.0, "hold": 0.2}


@pytest.fixture(scope="module")
def iiwa():
    """The iiwa-like URDF arm made flexible, with acceleration and jerk limits, by its robot file's overlay."""
    with pytest.warns(pf.ModelWarning, match=r"iiwa14_like_flex.yaml: 2 links branching off the URDF chain are left "
                                             r"out with their mass: 'finger_left', 'finger_right'"):
        return pf.Robot.from_yaml(IIWA)


def test_a_robot_file_overlays_its_urdf(iiwa):
    assert iiwa.dof == 7 and iiwa.is_flexible
    np.testing.assert_array_equal(iiwa.flexibility["stiffness"], [15000, 15000, 8000, 8000, 4000, 2000, 2000])
    assert iiwa.limits["tau_max"][0] == 320 and iiwa.limits["jerk_max"][6] == 80
    np.testing.assert_allclose(iiwa.tool, [0, 0, 0.145], atol=1e-15)
    # Written, it reads back to the same robot bit for bit, with no URDF needed any more.
    back = pf.Robot.from_yaml_string(iiwa.to_yaml())
    assert back.to_yaml() == iiwa.to_yaml()
    q = np.linspace(-0.5, 0.5, 7)
    np.testing.assert_array_equal(back.mass_matrix(q), iiwa.mass_matrix(q))
    np.testing.assert_array_equal(back.fk(q), iiwa.fk(q))


def test_from_urdf_overlays_as_the_robot_file_does(iiwa):
    overlay = yaml.safe_load(IIWA.read_text())["links"]
    keys = {k: [link[k] for link in overlay] for k in ("stiffness", "damping", "rotor_inertia", "qdd_max", "jerk_max")}
    with pytest.warns(pf.ModelWarning, match="finger_left"):
        robot = pf.Robot.from_urdf(IIWA.with_name("iiwa14_like.urdf"), "iiwa_link_0", "tool_point", **keys)
    for name in ("stiffness", "damping", "rotor_inertia"):
        np.testing.assert_array_equal(robot.flexibility[name], iiwa.flexibility[name])
    for name, values in iiwa.limits.items():
        np.testing.assert_array_equal(robot.limits[name], values)
    np.testing.assert_array_equal(robot.mass_matrix(np.full(7, 0.2)), iiwa.mass_matrix(np.full(7, 0.2)))
    with pytest.warns(pf.ModelWarning), pytest.raises(TypeError, match="unexpected keyword argument 'stifness'"):
        pf.Robot.from_urdf(IIWA.with_name("iiwa14_like.urdf"), "iiwa_link_0", "tool_point", stifness=1.0)


#: The URDF arms every pipeline test runs on: the iiwa-like test arm (a branch its import leaves out)
#: and the KUKA LBR iiwa URDF that PyBullet ships; per arm its robot file, the URDF's chain and the
#: warning its import gives.
URDF_ARMS = {
    "iiwa14_like": (IIWA, ("iiwa14_like.urdf", "iiwa_link_0", "tool_point"), "finger_left"),
    "kuka_lbr_iiwa": (IIWA.with_name("kuka_lbr_iiwa_flex.yaml"), ("kuka_lbr_iiwa.urdf", "lbr_iiwa_link_0",
                                                                  "lbr_iiwa_link_7"), None),
}


def _loaded(path, warning):
    """A robot file (or URDF) loaded, with the ModelWarning its URDF's branches give, or none."""
    if warning is None:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            return path() if callable(path) else pf.Robot.from_yaml(path)
    with pytest.warns(pf.ModelWarning, match=warning):
        return path() if callable(path) else pf.Robot.from_yaml(path)


@pytest.fixture(scope="module", params=sorted(URDF_ARMS))
def urdf_arm(request):
    """(name, the flexible arm of its robot file, its bare URDF chain, the URDF's branch warning)."""
    path, (urdf, base, tip), warning = URDF_ARMS[request.param]
    bare = lambda: pf.Robot.from_urdf(IIWA.with_name(urdf), base, tip)  # noqa: E731
    return request.param, _loaded(path, warning), bare, warning


def test_a_urdf_arm_plan_saves_loads_and_runs_bit_for_bit_in_psofnn_rt(tmp_path, urdf_arm, psofnn_rt, assert_same_log):
    _, arm, _, _ = urdf_arm
    plan = pf.Planner(arm, method="pid", particles=2, iterations=1, threads=1).plan(**IIWA_MOVE)
    path = tmp_path / "plan.yaml"
    plan.save(path)
    loaded = pf.Plan.load(path)
    assert loaded.to_yaml() == plan.to_yaml()
    csv = tmp_path / "log.csv"
    done = subprocess.run([str(psofnn_rt), str(path), "--csv", str(csv)], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    python_log = pf.ControlLoop.from_yaml(path).run()
    assert python_log.first_fault == pf.FaultCode.NONE
    assert_same_log(pf.LoopLog.from_csv(csv), python_log)
    assert_same_log(loaded.simulate(), python_log)


@pytest.mark.parametrize("method", ["scurve", "zvd"])
def test_the_limited_references_plan_on_a_urdf_arm_with_the_overlay_limits(urdf_arm, method):
    _, arm, bare, warning = urdf_arm
    plan = pf.Planner(arm, method=method, particles=2, iterations=1, threads=1).plan(**IIWA_MOVE)
    assert plan.simulate().first_fault == pf.FaultCode.NONE
    # Without the overlay the URDF arm cannot have these references: an S-curve needs acceleration
    # and jerk limits, a ZVD shaper a flexible joint's mode.
    with pytest.raises(ValueError, match="qdd_max|jerk_max|no flexible joint"):
        pf.Planner(_loaded(bare, warning), method=method, particles=2, iterations=1, threads=1).plan(**IIWA_MOVE)
