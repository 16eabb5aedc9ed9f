"""A robot written in Python behind ControlLoop's hardware boundary: the same cycle, speed filter and
safety supervisor as around the simulated world, and what the object gets wrong stops the loop safely."""
import math
import signal
import subprocess
import sys

import numpy as np
import pytest
import yaml

import psofnn as pf

Q0, QF = [0.0, 0.3, -0.6], [0.8, -0.2, 0.4]


class PlantRobot:
    """psofnn's own simulated arm driven from Python; its link encoder on `nan_joint` reads NaN from
    `nan_from` [s]."""

    def __init__(self, robot, nan_joint=None, nan_from=math.inf):
        self.plant, self.nan_joint, self.nan_from = pf.Plant(robot), nan_joint, nan_from

    def reset(self, q_start):
        self.plant.reset(q_start)
        return self.plant.q, self.plant.theta

    def read(self, t):
        q = self.plant.q
        if t >= self.nan_from - 1e-12:
            q[self.nan_joint] = math.nan
        return q, self.plant.theta

    def write(self, t, period, tau, brake):
        for j in np.flatnonzero(brake):
            self.plant.engage_brake(int(j))
        self.plant.advance(tau, period)

    def state(self):
        return self.plant.q, self.plant.qd, self.plant.theta


def _loop(robot, hardware=None, **options):
    return pf.ControlLoop(robot, pf.QuinticTrajectory(Q0, QF, 1.5), pf.Pid(robot, kp=40, kd=1), hardware=hardware,
                          period=1e-3, steps=4000, **options)


def test_a_python_robot_runs_the_loops_cycle_bit_for_bit(robot, assert_same_log):
    assert_same_log(_loop(robot, PlantRobot(robot)).run(), _loop(robot).run())


def test_a_failed_encoder_of_a_python_robot_is_held_as_in_the_simulated_world(robot, assert_same_log):
    nan = [{"type": "sensor_nan", "encoder": "link", "joint": 1, "start": 0.8}]
    python = _loop(robot, PlantRobot(robot, nan_joint=1, nan_from=0.8)).run()
    assert python.first_fault == pf.FaultCode.SENSOR_NAN
    assert_same_log(python, _loop(robot, faults=nan).run())


class Raising(PlantRobot):
    def __init__(self, robot, method, after):
        super().__init__(robot)
        self.method, self.after = method, after

    def read(self, t):
        if self.method == "read" and t >= self.after:
            raise ConnectionError("encoder bus lost")
        if self.method == "shape" and t >= self.after:
            return self.plant.q[:2], self.plant.theta
        return super().read(t)

    def write(self, t, period, tau, brake):
        if self.method == "write" and t >= self.after:
            raise ConnectionError("drive bus lost")
        super().write(t, period, tau, brake)


@pytest.mark.parametrize("method, error, match", [
    ("read", ConnectionError, "encoder bus lost"),
    ("write", ConnectionError, "drive bus lost"),
    ("shape", ValueError, "hardware.read: q: expected 3 values, got 2")])
def test_what_a_python_robot_gets_wrong_halts_the_loop_and_is_raised(robot, method, error, match):
    loop = _loop(robot, Raising(robot, method, after=0.5))
    with pytest.raises(error, match=match):
        loop.run()
    log = loop.log
    assert loop.halted and loop.in_safe_state
    assert abs(log.fault_cycle * log.period - 0.5) < 1e-9
    expected = pf.FaultCode.PLANT_DIVERGED if method == "write" else pf.FaultCode.SENSOR_MISSING
    assert log.first_fault == expected
    loop.run(10)  # halted: nothing more is read or written, and nothing more is raised
    assert loop.halted


def test_a_python_robot_must_have_the_four_methods(robot):
    class NoState:
        def reset(self, q_start):
            return q_start, q_start

        def read(self, t):
            return None, None

        def write(self, t, period, tau, brake):
            pass

    with pytest.raises(ValueError, match=r"hardware: must have a method state\(\)"):
        _loop(robot, NoState())


def test_the_encoder_filter_on_its_own_is_the_documented_filter(robot):
    """Low-passed differences of consecutive values, bit for bit; a failed value holds the last reading's."""
    ours = pf.EncoderFilter(robot, velocity_cutoff_hz=200.0, period=1e-3)
    a = 1.0 - math.exp(-2.0 * math.pi * 200.0 * 1e-3)
    rng = np.random.default_rng(5)
    q, theta = np.array(Q0), np.array(Q0) + 0.01
    ours.reset(q, theta)
    speed, previous = np.zeros(3), None
    for k in range(200):
        q = q + rng.normal(0.0, 1e-4, 3)
        reading = ours.read(q, theta)
        speed = np.zeros(3) if previous is None else speed + a * ((q - previous) / 1e-3 - speed)
        previous = q
        np.testing.assert_array_equal(reading["qd"], speed)
        assert reading["faults"] == 0 and reading["link_ok"].all() and reading["motor_ok"].all()
    failed = q.copy()
    failed[2] = math.nan
    reading = ours.read(failed, theta)
    assert reading["faults"] == int(pf.FaultCode.SENSOR_NAN) and not reading["link_ok"][2]
    assert reading["q"][2] == q[2] and reading["qd"][2] == 0.0
    missing = ours.read(None, None)
    assert missing["faults"] == int(pf.FaultCode.SENSOR_MISSING) and not missing["motor_ok"].any()
    with pytest.raises(ValueError, match="EncoderFilter.read: q: expected 3 values, got 2"):
        ours.read(q[:2], theta)
    with pytest.raises(ValueError, match="velocity_cutoff_hz: must be finite and > 0, got -1"):
        pf.EncoderFilter(robot, velocity_cutoff_hz=-1.0)


def test_a_saved_plan_runs_on_a_python_robot(test_data, assert_same_log):
    """Plan.simulate(hardware=...) is the plan's own loop (its safety, filter, period and steps) around
    the robot: the same log as the loop config with the robot's conditions (no noise or disturbance)."""
    path = test_data / "control" / "paper3_pid_plan.yaml"
    plan = pf.Plan.load(path)
    config = yaml.safe_load(path.read_text())
    config["sensors"].update(link_noise=0.0, motor_noise=0.0)
    config["disturbances"] = {"seed": 0, "torques": [], "payload_changes": []}

    class Loaded(PlantRobot):
        def __init__(self, robot):
            super().__init__(robot)
            self.plant = pf.Plant(robot, payload=config["plant"]["payload"])

    on_robot = plan.simulate(hardware=Loaded(plan.robot))
    assert on_robot.size == plan.steps
    assert_same_log(on_robot, pf.ControlLoop.from_yaml(yaml.safe_dump(config)).run())
    with pytest.raises(ValueError, match="simulate: disturbances: a plan run on hardware has the robot's own"):
        plan.simulate({"seed": 1}, hardware=Loaded(plan.robot))


@pytest.fixture
def served_plan(psofnn_rt, test_data):
    """psofnn_rt --serve of a saved plan's simulated world on a free UDP port: (plan path, endpoint)."""
    path = test_data / "control" / "paper3_pid_plan.yaml"
    server = subprocess.Popen([str(psofnn_rt), str(path), "--serve", "udp:127.0.0.1:0"], stdout=subprocess.PIPE,
                              text=True)
    try:
        line = server.stdout.readline()
        assert line.startswith("serving udp:127.0.0.1:"), line
        yield path, line.split()[1]
    finally:
        server.send_signal(signal.SIGTERM)
        assert server.wait(timeout=30) == 0
        assert server.stdout.read().startswith("answered ")
        server.stdout.close()


def test_a_plan_runs_on_a_robot_in_another_process_bit_for_bit(served_plan, assert_same_log):
    """hardware="udp:HOST:PORT": the plan's loop against its own world served by psofnn_rt --serve
    gives the log of one process, and again on a second run (the robot is reset)."""
    path, endpoint = served_plan
    plan = pf.Plan.load(path)
    own = plan.simulate()
    assert_same_log(plan.simulate(hardware=endpoint), own)
    assert_same_log(plan.simulate(hardware=endpoint, hardware_timeout=5.0), own)


def test_an_endpoint_that_names_no_robot_is_a_clear_error(robot):
    with pytest.raises(ValueError, match=r"hardware: must be udp:HOST:PORT or shm:NAME, got 'tcp:x'"):
        _loop(robot, hardware="tcp:x")
    with pytest.raises(ValueError, match=r"hardware: no robot serves /dev/shm/psofnn-nobody-here"):
        _loop(robot, hardware="shm:nobody-here")
    with pytest.raises(ValueError, match=r"hardware.timeout: must be finite and > 0 s, got -1"):
        pf.ControlLoop(robot, pf.QuinticTrajectory(Q0, QF, 1.5), pf.Pid(robot, kp=40, kd=1), hardware="udp:127.0.0.1:9",
                       hardware_timeout=-1.0)


SERVE_FAILING_ROBOT = """
import math, sys
import numpy as np
import psofnn as pf

class Robot:
    def __init__(self, robot):
        self.plant, self.reads = pf.Plant(robot, payload=0.1), 0
    def reset(self, q_start):
        self.plant.reset(q_start)
        return self.plant.q, self.plant.theta
    def read(self, t):
        self.reads += 1
        if self.reads > 200:
            raise RuntimeError("encoder bus down")
        return self.plant.q, self.plant.theta
    def write(self, t, period, tau, brake):
        self.plant.advance(tau, period)
    def state(self):
        return self.plant.q, self.plant.qd, self.plant.theta

robot = pf.Plan.load(sys.argv[1]).robot
pf.serve_robot(robot, Robot(robot), "udp:127.0.0.1:0", ready=lambda e: print("serving", e, flush=True))
"""


def test_a_served_python_robot_that_raises_halts_the_loop_and_the_server_raises(psofnn_rt, test_data, tmp_path):
    """pf.serve_robot: a Python robot object behind the hardware packets. When it raises, its sample
    is missing and serving stops, so the loop in the other process faults (sensor_missing) and halts
    (its write unconfirmed); serve_robot raises what the object raised."""
    path = test_data / "control" / "paper3_pid_plan.yaml"
    script = tmp_path / "serve.py"
    script.write_text(SERVE_FAILING_ROBOT)
    server = subprocess.Popen([sys.executable, str(script), str(path)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    line = server.stdout.readline()
    assert line.startswith("serving udp:127.0.0.1:"), line + server.stderr.read()
    run = subprocess.run([str(psofnn_rt), str(path), "--hardware", line.split()[1]], capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "fault: sensor_missing at cycle 200" in run.stdout
    assert "the loop halted" in run.stdout
    assert "lost 1" in run.stdout
    assert server.wait(timeout=30) == 1
    assert "RuntimeError: encoder bus down" in server.stderr.read()
    server.stdout.close()
    server.stderr.close()
