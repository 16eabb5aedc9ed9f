"""MuJoCo as an independent plant (the [mujoco] extra): the model built from a robot file agrees with
psofnn's dynamics and plant to round-off, and a plan's loop closed around it through the hardware
boundary gives the same run."""
import math
import pathlib
import signal
import subprocess
import sys

import numpy as np
import pytest
import yaml

import psofnn as pf

mujoco = pytest.importorskip("mujoco")
from psofnn.mujoco_plant import MujocoRobot, mjcf  # noqa: E402  (needs MuJoCo)

STARTS = {"paper3": [0.0, 0.3, -0.6], "arm7_flex": [0.0, 0.5, 0.0, -1.0, 0.0, 0.6, 0.0],
          "kuka_lbr_iiwa_flex": [0.0, 0.5, 0.0, -1.0, 0.0, 0.6, 0.0]}


@pytest.fixture(scope="module", params=sorted(STARTS))
def arm(request, test_data):
    """The presets (DH rows) and the KUKA iiwa URDF made flexible by its robot file (joint frames)."""
    name = request.param
    if hasattr(pf.robots, name):
        return name, getattr(pf.robots, name)()
    return name, pf.Robot.from_yaml(test_data / "urdf" / f"{name}.yaml")


def test_mass_matrix_and_bias_forces_agree_with_psofnn(arm):
    _, robot = arm
    sim = MujocoRobot(robot)
    m, d = sim.model, sim.data
    link = sim._link_dof
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, qd = rng.uniform(-1.5, 1.5, robot.dof), rng.uniform(-2.0, 2.0, robot.dof)
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        d.qpos[sim._link], d.qpos[sim._motor] = q, q
        d.qvel[sim._link_dof], d.qvel[sim._motor_dof] = qd, qd
        mujoco.mj_forward(m, d)
        mass = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, mass)
        links = mass[np.ix_(link, link)] - np.diag(m.dof_armature[link])
        np.testing.assert_allclose(links, robot.mass_matrix(q), rtol=0, atol=1e-13)
        bias = robot.nonlinear_effects(q, qd)
        np.testing.assert_allclose(d.qfrc_bias[link], bias, rtol=0, atol=1e-12 * max(1.0, np.abs(bias).max()))


@pytest.mark.parametrize("payload", [0.0, 0.2])
def test_open_loop_motion_agrees_with_the_plant(arm, payload):
    name, robot = arm
    sim, plant = MujocoRobot(robot, payload=payload), pf.Plant(robot, payload=payload)
    q0 = np.array(STARTS[name])
    plant.reset(q0)
    q, theta = sim.reset(q0)
    np.testing.assert_array_equal(q, plant.q)
    np.testing.assert_allclose(theta, plant.theta, rtol=0, atol=1e-15)
    gravity, tau_max = robot.with_payload(payload).gravity_torques(q0), robot.limits["tau_max"]
    worst = 0.0
    for k in range(1000):
        tau = gravity + 1e-3 * tau_max * np.sin(2 * math.pi * (1 + np.arange(robot.dof)) * k * 1e-3)
        plant.advance(tau, 1e-3)
        sim.write(k * 1e-3, 1e-3, tau, np.zeros(robot.dof, dtype=bool))
        q, theta = sim.read(k * 1e-3)
        worst = max(worst, np.abs(q - plant.q).max(), np.abs(theta - plant.theta).max())
    assert np.abs(plant.q - q0).max() > 0.04  # it moved
    assert worst < 1e-11


#: The loop configs (tests/data/control) whose controller, reference, payload and safety options the
#: closed loops take; MuJoCo has none of their sensor noise and disturbances, so neither loop does.
CONFIGS = {"paper3": "paper3_pid", "arm7_flex": "arm7_flex_pid"}


def _loops(control_config, name, hardware, **extra):
    """The config's loop in-process and around ``hardware(robot, payload)``."""
    path = control_config(CONFIGS[name])
    config = yaml.safe_load(path.read_text())
    base = pf.ControlLoop.from_yaml(str(path))
    robot = pf.Robot.from_yaml(str(path.parent / config["robot"]))
    payload = config["plant"]["payload"]
    options = dict(period=config.get("period", 1e-3), steps=config.get("steps", 3000), plant={"payload": payload},
                   safety=config.get("safety", {}))
    inside = pf.ControlLoop(robot, base.reference, base.controller, **options, **extra)
    outside = pf.ControlLoop(robot, base.reference, base.controller, hardware=hardware(robot, payload), **options)
    return robot, inside, outside


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_a_loop_closed_around_mujoco_gives_the_same_run(name, control_config):
    robot, inside, outside = _loops(control_config, name, lambda robot, payload: MujocoRobot(robot, payload=payload))
    a, b = outside.run(), inside.run()
    assert a.first_fault == b.first_fault == pf.FaultCode.NONE
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)  # measured: 2.3e-14 (paper3), 2.4e-15 rad
    np.testing.assert_allclose(a.tau, b.tau, rtol=0, atol=1e-9 * np.abs(b.tau).max())
    ours, theirs = (pf.evaluate(log, robot, hold_start=1.5) for log in (a, b))
    assert ours.tool_rms_mm == pytest.approx(theirs.tool_rms_mm, rel=1e-9)
    assert ours.jitter_peak_mm == pytest.approx(theirs.jitter_peak_mm, rel=1e-9)


class _FailingLinkEncoder(MujocoRobot):
    """Joint 1's link encoder reads NaN from 0.5 s."""

    def read(self, t):
        q, theta = super().read(t)
        if t >= 0.5 - 1e-12:
            q[1] = math.nan
        return q, theta


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_a_fault_is_held_on_mujoco_by_the_same_supervisor(name, control_config):
    nan = [{"type": "sensor_nan", "encoder": "link", "joint": 1, "start": 0.5}]
    robot, inside, outside = _loops(control_config, name, lambda robot, payload: _FailingLinkEncoder(robot, payload),
                                    faults=nan)
    a, b = outside.run(), inside.run()
    assert a.first_fault == b.first_fault == pf.FaultCode.SENSOR_NAN and a.fault_cycle == b.fault_cycle
    assert outside.in_safe_state
    # The supervisor's decisions are the same; the brakes differ in how often they are evaluated.
    np.testing.assert_array_equal(a.faults, b.faults)
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-9)  # measured: 9.1e-12 (paper3), 2.5e-14 rad
    assert np.abs(a.qd[-100:]).max() < 0.01


def test_mjcf_refuses_a_bad_payload_and_names_it():
    with pytest.raises(ValueError, match="mjcf: payload: must be finite and >= 0, got -1.0"):
        mjcf(pf.robots.paper3(), payload=-1.0)
    assert "payload" in mjcf(pf.robots.paper3(), payload=0.2)


def test_mujoco_served_to_a_loop_in_another_process_runs_as_in_one(test_data, psofnn_rt, tmp_path):
    """psofnn serve-mujoco behind the hardware packets: psofnn_rt --hardware against it logs what the
    plan's loop around the same MuJoCo arm logs in one process, bit for bit."""
    path = test_data / "control" / "paper3_pid_plan.yaml"
    plan = pf.Plan.load(path)
    payload = yaml.safe_load(path.read_text())["plant"]["payload"]
    here = plan.simulate(hardware=MujocoRobot(plan.robot, payload=payload))
    command = [str(pathlib.Path(sys.executable).parent / "psofnn"), "serve-mujoco", str(path), "--at", "udp:127.0.0.1:0"]
    server = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        line = server.stdout.readline()
        assert line.startswith("serving udp:127.0.0.1:"), line
        csv = tmp_path / "log.csv"
        run = subprocess.run([str(psofnn_rt), str(path), "--hardware", line.split()[1], "--csv", str(csv)],
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stdout + run.stderr
        there = pf.LoopLog.from_csv(str(csv))
        for name in ("q", "qd", "theta", "tau", "tool", "faults"):
            assert np.array_equal(getattr(here, name), getattr(there, name)), name
    finally:
        server.send_signal(signal.SIGTERM)
        assert server.wait(timeout=30) == 0
        assert server.stdout.read().startswith("answered 6003 requests")
        server.stdout.close()
