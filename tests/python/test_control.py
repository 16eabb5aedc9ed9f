"""Control layer from Python: loops, zero-copy logs, metrics, faults, psofnn_rt parity, bad input."""
import math
import re
import signal
import subprocess
import time

import numpy as np
import pytest

import psofnn as pf

Q0, QF = [0.0, 0.3, -0.6], [1.0, 0.9, -1.2]


def test_log_arrays_view_the_preallocated_buffers(control_config):
    fnn_config = control_config("paper3_fnn")
    loop = pf.ControlLoop.from_yaml(str(fnn_config))
    log = loop.run(1000)
    assert log.size == 1000 and log.capacity == 3000
    assert log.q.shape == (1000, 3) and log.tool.shape == (1000, 3) and log.links.shape == (1000, 3, 3)
    q = log.q
    assert not q.flags["OWNDATA"]
    before = q.copy()
    loop.reset()
    loop.run(1000)
    # Same buffer, refilled with the same (deterministic) numbers.
    assert np.shares_memory(q, loop.log.q)
    assert np.array_equal(before, loop.log.q)
    assert np.array_equal(log.t, np.arange(1000) * 1e-3)


def test_constructed_loop_equals_yaml_loop(robot, control_config, assert_same_log):
    fnn_config = control_config("paper3_fnn")
    reference = pf.QuinticTrajectory(Q0, QF, 1.5)
    fnn = pf.FnnController(robot, kp=[40, 40, 10], kd=[1.0, 1.0, 0.3], learning_rate=0.001, rules=15, seed=3,
                           error_range=0.02, rate_range=0.2)
    options = {
        "plant": {"payload": 0.1, "substeps": 1},
        "sensors": {"noise": 2e-5, "velocity_cutoff_hz": 200, "seed": 1},
        "disturbances": {"seed": 2, "torques": [
            {"type": "sine", "amplitude": 0.05, "frequency_hz": 3, "joint": "all", "start": 0, "stop": 1.5},
            {"type": "sine", "amplitude": 0.02, "frequency_hz": 7, "joint": "all", "start": 0, "stop": 1.5}]},
        "period": 0.001, "steps": 3000,
    }
    built = pf.ControlLoop(robot, reference, fnn, **options).run()
    assert_same_log(built, pf.ControlLoop.from_yaml(str(fnn_config)).run())


def test_fnn_integral_action_removes_the_static_error_of_an_unmodelled_payload(robot):
    reference = pf.QuinticTrajectory(Q0, QF, 1.5)

    def static_error_mm(ki):
        fnn = pf.FnnController(robot, kp=[40, 40, 10], kd=[1.0, 1.0, 0.3], ki=ki)
        loop = pf.ControlLoop(robot, reference, fnn, plant={"payload": 0.3}, period=1e-3, steps=4500)
        loop.run()
        return loop.evaluate().static_error_mm

    without, with_integral = static_error_mm(None), static_error_mm([80, 80, 20])
    assert without > 1.0 and with_integral < 0.01 * without


def test_python_and_psofnn_rt_give_identical_logs(tmp_path, psofnn_rt, control_config, assert_same_log):
    for config in (control_config("paper3_fnn"), control_config("paper3_ct"), control_config("paper3_fnn_model")):
        csv = tmp_path / "log.csv"
        done = subprocess.run([str(psofnn_rt), str(config), "--csv", str(csv)], capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stderr
        assert_same_log(pf.LoopLog.from_csv(str(csv)), pf.ControlLoop.from_yaml(str(config)).run())


def test_a_low_passed_rate_input_runs_the_same_in_python_and_psofnn_rt(tmp_path, psofnn_rt, control_config,
                                                                         assert_same_log, robot):
    text = control_config("paper3_fnn").read_text().replace("  learning_rate: 0.001\n",
                                                             "  learning_rate: 0.001\n  rate_cutoff_hz: 20\n")
    config = tmp_path / "rate_filtered.yaml"
    config.write_text(text.replace("../../../data/paper3.yaml", str(pf.robots.preset_path("paper3"))))
    csv = tmp_path / "log.csv"
    done = subprocess.run([str(psofnn_rt), str(config), "--csv", str(csv)], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    filtered = pf.ControlLoop.from_yaml(str(config)).run()
    assert_same_log(pf.LoopLog.from_csv(str(csv)), filtered)
    assert not np.array_equal(filtered.tau, pf.ControlLoop.from_yaml(str(control_config("paper3_fnn"))).run().tau)
    assert "rate_cutoff_hz: 20" in pf.FnnController(robot, kp=40, kd=1, rate_cutoff_hz=20.0).to_yaml()
    with pytest.raises(ValueError, match=r"controller\.rate_cutoff_hz: must be in \[0, 1e6\] Hz, got -1"):
        pf.FnnController(robot, kp=40, kd=1, rate_cutoff_hz=-1.0)


def test_log_csv_reads_back_bit_for_bit_and_names_a_bad_header(control_config, tmp_path, assert_same_log):
    log = pf.ControlLoop.from_yaml(str(control_config("paper3_pid"))).run(50)
    path = tmp_path / "log.csv"
    log.to_csv(str(path))
    assert path.read_text().startswith("t,q_ref0,q_ref1,q_ref2,qd_ref0,")
    back = pf.LoopLog.from_csv(str(path))
    assert_same_log(back, log)
    assert back.period == log.period and back.capacity == 50
    path.write_text("t,q0\n0,1\n")
    with pytest.raises(ValueError, match="log.csv: line 1: not the header of a log"):
        pf.LoopLog.from_csv(str(path))


def test_a_cut_last_row_is_an_error_or_dropped_with_a_warning(control_config, tmp_path, assert_same_log):
    log = pf.ControlLoop.from_yaml(str(control_config("paper3_pid"))).run(50)
    path = tmp_path / "log.csv"
    log.to_csv(str(path))
    path.write_bytes(path.read_bytes()[:-9])  # killed while the 50th row was written
    with pytest.raises(ValueError, match="line 51: the last row has no line end"):
        pf.LoopLog.from_csv(str(path))
    with pytest.warns(UserWarning, match="line 51: .* left out"):
        back = pf.LoopLog.from_csv(str(path), drop_partial=True)
    assert_same_log(back, pf.ControlLoop.from_yaml(str(control_config("paper3_pid"))).run(49))


def test_evaluate_matches_the_loop_and_hand_checks(robot, control_config):
    pid_config = control_config("paper3_pid")
    loop = pf.ControlLoop.from_yaml(str(pid_config))
    log = loop.run()
    metrics = pf.evaluate(log, robot, loop.hold_start).to_dict()
    assert metrics.keys() == loop.evaluate().to_dict().keys()
    for key, value in loop.evaluate().to_dict().items():
        assert np.array_equal(metrics[key], value), key
        assert np.array_equal(getattr(loop.evaluate(), key), value), key
    error = log.q_ref - log.q
    assert np.allclose(metrics["rms_error"], np.sqrt(np.mean(error ** 2, axis=0)), rtol=1e-12)
    assert np.allclose(metrics["peak_error"], np.abs(error).max(axis=0), rtol=1e-12)
    hold_t, hold = log.t[log.t >= 1.5], log.tool[log.t >= 1.5]
    # The vibration: minus the least-squares line over the 1 s window centred on each row (shifted
    # inside the hold window at its ends), here fitted by numpy window by window.
    width = 1000
    trend = np.empty_like(hold)
    for k in range(len(hold)):
        s = min(max(k - width // 2, 0), len(hold) - width)
        for axis in range(3):
            line = np.polyfit(hold_t[s:s + width] - hold_t[0], hold[s:s + width, axis], 1)
            trend[k, axis] = np.polyval(line, hold_t[k] - hold_t[0])
    vibration = 1e3 * (hold - trend)
    norm = np.linalg.norm(vibration, axis=1)
    assert math.isclose(metrics["jitter_peak_mm"], norm.max(), rel_tol=1e-6)
    assert math.isclose(metrics["jitter_rms_mm"], np.sqrt(np.mean(norm ** 2)), rel_tol=1e-6)
    first = vibration[hold_t - hold_t[0] < 0.5]
    assert math.isclose(metrics["oscillation_pp_mm"], np.linalg.norm(first.max(axis=0) - first.min(axis=0)),
                        rel_tol=1e-6)
    assert math.isclose(metrics["drift_mm"], 1e3 * np.linalg.norm(trend - trend[-1], axis=1).max(), rel_tol=1e-6)
    assert metrics["hold_samples"] == len(hold)
    assert np.allclose(metrics["torque_peak"], np.abs(log.tau).max(axis=0))


def test_sensor_fault_enters_the_safe_state(monkeypatch, control_config):
    pid_config = control_config("paper3_pid")
    text = pid_config.read_text() + "faults: [{type: sensor_nan, joint: 1, start: 0.5, stop: 0.6}]\n"
    monkeypatch.chdir(pid_config.parent)  # the config's robot path is relative
    loop = pf.ControlLoop.from_yaml(text)
    statuses = [loop.step() for _ in range(502)]
    assert statuses[499] == pf.LoopStatus.OK
    assert statuses[500] == pf.LoopStatus.FAULT
    assert statuses[501] == pf.LoopStatus.SAFE
    log = loop.run()
    assert log.first_fault == pf.FaultCode.SENSOR_NAN and log.fault_cycle == 500
    assert log.faults[500] & int(pf.FaultCode.SENSOR_NAN)
    assert np.isfinite(log.tau).all() and (np.abs(log.tau) <= [5, 5, 2]).all()
    assert loop.in_safe_state


def test_the_safe_state_brakes_a_joint_left_without_trusted_encoder(monkeypatch, control_config):
    pid_config = control_config("paper3_pid")
    text = pid_config.read_text() + ("faults: [{type: sensor_missing, joint: 1, start: 0.5},"
                                     " {type: sensor_missing, encoder: motor, joint: 1, start: 0.5}]\n")
    monkeypatch.chdir(pid_config.parent)
    loop = pf.ControlLoop.from_yaml(text)
    loop.run(499)
    assert not loop.plant.braked.any()
    loop.run()
    # Joint 1 at once, the others once still after brake_delay; the links ring on their springs, in place.
    assert loop.plant.braked.dtype == bool and loop.plant.braked.all()
    assert loop.log.fault_cycle == 500 and np.ptp(loop.log.q[-500:], axis=0).max() < 0.01
    options = pf.LoopOptions()
    assert options.safety.brake_delay == 2.0 and options.safety.monitor_angle == 0.25
    assert options.plant.brake_torque is None and options.plant.brake_frequency_hz == 50.0
    with pytest.raises(ValueError, match=r"safety.brake_delay: must be > 0 s \(inf: never\), got 0"):
        pf.ControlLoop.from_yaml(text + "safety: {brake_delay: 0}\n")


def test_plant_brakes_hold_and_name_a_bad_joint(robot):
    plant = pf.Plant(robot)
    plant.reset([0.1, 0.5, -0.4])
    for joint in range(3):
        plant.engage_brake(joint)
    for _ in range(1000):
        plant.advance([0.0, 0.0, 0.0], 1e-3)
    assert np.abs(plant.q - [0.1, 0.5, -0.4]).max() < 1e-3
    with pytest.raises(ValueError, match=r"joint: must be in \[0, 3\), got 3"):
        plant.engage_brake(3)


def test_plant_saturates_and_conserves_energy(robot):
    plant = pf.Plant(robot, payload=0.1, substeps=4)
    plant.reset([0.1, 0.5, -0.4])
    assert plant.is_flexible and "flexible" in repr(plant)
    assert plant.advance([100.0, 0.0, -9.0], 1e-3) == pf.PlantStatus.OK
    assert np.array_equal(plant.applied_torque, [5.0, 0.0, -2.0])
    with pytest.raises(ValueError, match=r"tau\[0\]: must be finite"):
        plant.advance([math.nan, 0.0, 0.0], 1e-3)
    assert plant.advance([0.0, 0.0, 0.0], 1e-3, tau_link=[1e9, 0.0, 0.0]) == pf.PlantStatus.DIVERGED
    free = pf.Plant(robot.rigid())
    free.set_state([0.2, 0.5, -0.9], [0.5, -0.3, 0.8], [0.2, 0.5, -0.9], [0.5, -0.3, 0.8])
    e0 = free.energy()
    for _ in range(400):
        free.advance([0.0, 0.0, 0.0], 2.5e-4)
    assert abs(free.energy() - e0) < 1e-5


def test_controllers_parameters_and_yaml_round_trip(monkeypatch, robot, control_config):
    pid_config = control_config("paper3_pid")
    monkeypatch.chdir(pid_config.parent)
    controllers = [pf.Pid(robot, kp=[40, 40, 10], kd=1.0, ki=5.0),
                   pf.ComputedTorque(robot, kp=400, kd=40, motor_kp=[40, 40, 10], motor_kd=1.0),
                   pf.FnnController(robot, kp=40, kd=1, learning_rate=0.01),
                   pf.FnnController(robot, kp=40, kd=1, learning_rate=0.01, ki=[2, 2, 0.5])]
    assert controllers[3].parameter_names[6:10] == ["ki[0]", "ki[1]", "ki[2]", "learning_rate"]
    for c in controllers:
        p = c.parameters
        assert len(c.parameter_names) == len(p)
        p[0] = 12.5
        c.set_parameters(p)
        assert np.array_equal(c.parameters, p)
        text = pid_config.read_text().split("controller:")[0] + "controller:\n" + "".join(
            "  " + line + "\n" for line in c.to_yaml().splitlines())
        text += "reference: {type: quintic, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5}\n"
        assert np.array_equal(pf.ControlLoop.from_yaml(text).controller.parameters, p)
        tau = c.compute(Q0, [0, 0, 0], Q0, [0, 0, 0])
        assert tau.shape == (3,) and np.isfinite(tau).all()
    assert "Pid" in repr(controllers[0])


def test_bad_inputs_raise_value_error_naming_the_value(monkeypatch, robot, control_config):
    pid_config = control_config("paper3_pid")
    monkeypatch.chdir(pid_config.parent)
    with pytest.raises(ValueError, match=r"controller\.kp\[2\]: must be finite and >= 0, got -1"):
        pf.Pid(robot, kp=[40, 40, -1], kd=1)
    with pytest.raises(ValueError, match="kp"):
        pf.Pid(robot, kp=[40, 40], kd=1)
    with pytest.raises(ValueError, match=r"plant\.payload"):
        pf.Plant(robot, payload=-1.0)
    with pytest.raises(ValueError, match=r"plant\.substep: unknown key"):
        pf.ControlLoop(robot, pf.QuinticTrajectory(Q0, QF, 1.5), pf.Pid(robot, kp=40, kd=1), plant={"substep": 2})
    with pytest.raises(ValueError, match=r"period: must be in \(0, 1\] s, got -0.001"):
        pf.ControlLoop(robot, pf.QuinticTrajectory(Q0, QF, 1.5), pf.Pid(robot, kp=40, kd=1), period=-0.001)
    with pytest.raises(ValueError, match="reference.dof"):
        pf.ControlLoop(robot, pf.QuinticTrajectory([0, 0], [1, 1], 1.0), pf.Pid(robot, kp=40, kd=1))
    with pytest.raises(ValueError, match=r"controller\.type: must be one of"):
        pf.ControlLoop.from_yaml(pid_config.read_text().replace("type: pid", "type: lqr"))
    with pytest.raises(ValueError, match=r"parameters\[0\] \(kp\[0\]\)"):
        pf.Pid(robot, kp=40, kd=1).set_parameters([-1.0] * 9)
    with pytest.raises(ValueError, match="expected 9 values"):
        pf.Pid(robot, kp=40, kd=1).set_parameters([1.0])
    with pytest.raises(ValueError, match="must be finite"):
        pf.Pid(robot, kp=40, kd=1).compute([math.nan, 0, 0], [0, 0, 0], Q0, [0, 0, 0])
    log = pf.ControlLoop.from_yaml(str(pid_config)).run(10)
    with pytest.raises(ValueError, match="hold_start"):
        pf.evaluate(log, robot, math.nan)
    with pytest.raises(ValueError, match=r"log\.size"):
        pf.evaluate(pf.ControlLoop.from_yaml(str(pid_config)).log, robot, 0.0)


def pid_text(config, steps=3000, disturbances=None):
    """The loop config `config` with an absolute robot path, `steps` cycles and other disturbances."""
    text = config.read_text()
    relative = text.split("robot: ", 1)[1].split("\n", 1)[0]
    text = text.replace(f"robot: {relative}", f"robot: {(config.parent / relative).resolve()}")
    text = text.replace("steps: 3000", f"steps: {steps}")
    if disturbances is not None:
        head, tail = text.split("disturbances:")
        text = head + f"disturbances: {disturbances}\ncontroller:" + tail.split("controller:")[1]
    return text


def test_log_arrays_are_read_only_views(control_config, log_fields):
    log = pf.ControlLoop.from_yaml(str(control_config("paper3_pid"))).run(10)
    for name in log_fields:
        array = getattr(log, name)
        assert not array.flags.writeable, name
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
    assert np.array(log.q).flags.writeable  # a copy is the user's


def test_ctrl_c_stops_a_long_run_between_cycles(control_config, interrupt_after):
    loop = pf.ControlLoop.from_yaml(pid_text(control_config("paper3_pid"), steps=1000000))
    interrupt_after(0.3)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        loop.run(10**7)  # about 1.7 s uninterrupted
    assert time.monotonic() - start < 1.2
    assert 0 < loop.cycle < 1000000 and loop.log.size == loop.cycle
    loop.run(10)  # still usable after the interrupt
    assert loop.log.size == loop.cycle


def test_psofnn_rt_finishes_the_cycle_on_sigint_and_sigterm(control_config, psofnn_rt, tmp_path):
    config = tmp_path / "long.yaml"
    config.write_text(pid_text(control_config("paper3_pid"), steps=100000))
    for sig in (signal.SIGINT, signal.SIGTERM):
        csv = tmp_path / "log.csv"
        # --realtime paces the run at 1 ms a cycle: 100 s unless stopped.
        proc = subprocess.Popen([str(psofnn_rt), str(config), "--realtime", "--csv", str(csv)], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        time.sleep(0.5)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 130, err
        rows = pf.LoopLog.from_csv(str(csv)).size
        assert 10 < rows < 100000
        assert f"stopped by {sig.name} after {rows} cycles" in out and f"cycles {rows} " in out


def test_psofnn_rt_steps_bounds_and_halt_message(control_config, psofnn_rt, tmp_path):
    pid_config = control_config("paper3_pid")
    done = subprocess.run([str(psofnn_rt), str(pid_config), "--steps", "0"], capture_output=True, text=True,
                          check=False)
    assert done.returncode == 2 and "not in range 1 to 10000000" in done.stderr + done.stdout
    assert len(done.stderr + done.stdout) < 300
    config = tmp_path / "diverges.yaml"
    config.write_text(pid_text(pid_config, disturbances="{torques: [{type: step, amplitude: 1.0e9, joint: 0, side: link, start: 0.3}]}"))
    done = subprocess.run([str(psofnn_rt), str(config)], capture_output=True, text=True, check=False)
    assert done.returncode == 1, done.stderr
    assert "plant_diverged" in done.stdout and "halted" in done.stdout and "ran on" not in done.stdout


def test_per_joint_networks_from_keywords_or_a_list_and_a_wrong_count_named(robot):
    fnn = pf.FnnController(robot, kp=[40, 40, 10], kd=[1, 1, 0.3], rules=5, per_joint=True)
    assert [(n.inputs, n.rules, n.outputs) for n in fnn.networks] == [(2, 5, 1)] * 3
    assert fnn.parameter_names[7] == "network[0].centre[0][0]" and len(fnn.network_parameters) == 3 * 25
    again = pf.FnnController(robot, kp=[40, 40, 10], kd=[1, 1, 0.3], network=fnn.networks)
    np.testing.assert_array_equal(again.parameters, fnn.parameters)
    coupled = pf.FnnController(robot, kp=[40, 40, 10], kd=[1, 1, 0.3], rules=5)
    assert [(n.inputs, n.outputs) for n in coupled.networks] == [(6, 3)]
    with pytest.raises(ValueError, match=re.escape("controller.network: must be one network or one per joint (3)")):
        pf.FnnController(robot, kp=1.0, kd=0.1, network=fnn.networks[:2])


def test_the_motor_side_laws_keywords_build_its_additions_and_name_a_bad_one(robot):
    pid = pf.Pid(robot, kp=[40, 40, 10], kd=[1, 1, 0.3], flatness_feedforward=True, torque_kp=0.5,
                 torque_kd=[0.01, 0.01, 0.005], payload_estimate=True, payload_rate=3.0)
    assert pid.parameter_names[-7:] == ["torque_kp[0]", "torque_kp[1]", "torque_kp[2]", "torque_kd[0]",
                                        "torque_kd[1]", "torque_kd[2]", "payload_rate"]
    assert pid.parameters[-1] == 3.0 and pid.payload == 0.0
    fnn = pf.FnnController(robot, kp=[40, 40, 10], kd=[1, 1, 0.3], payload_estimate=True)
    assert fnn.parameter_names[6] == "payload_rate"
    with pytest.raises(TypeError, match="unexpected keyword argument 'torque_k'"):
        pf.Pid(robot, kp=1.0, kd=0.1, torque_k=1.0)
    with pytest.raises(ValueError, match=re.escape("controller.torque_kd: must be given together with torque_kp")):
        pf.Pid(robot, kp=1.0, kd=0.1, torque_kp=1.0)
    with pytest.raises(ValueError, match=re.escape("controller.payload_max: must be finite and > 0 [kg], got -1")):
        pf.FnnController(robot, kp=1.0, kd=0.1, payload_estimate=True, payload_max=-1.0)
    options = pf.PidOptions(flatness_feedforward=True, payload_rate=4.0)
    assert options.flatness_feedforward and options.payload_rate == 4.0 and options.torque_kp is None


def test_returned_arrays_have_the_documented_dtypes(robot):
    assert robot.fk(np.zeros(3)).dtype == np.float64
    assert robot.mass_matrix(np.zeros((2, 3), dtype=np.float32)).dtype == np.float64
    log = pf.Planner(robot, method="pid", particles=2, iterations=1, threads=1).plan(**pf.PAPER3_MOVE).simulate()
    for name in ("t", "q_ref", "q", "qd", "theta", "tau", "tool", "links"):
        array = getattr(log, name)
        assert array.dtype == np.float64 and array.flags["C_CONTIGUOUS"], name
    assert log.faults.dtype == np.int32


def test_log_from_arrays_is_the_loops_log_and_names_a_bad_array(control_config, robot, assert_same_log):
    loop = pf.ControlLoop.from_yaml(str(control_config("paper3_pid")))
    log = loop.run()
    assert log.fault_cycle < 0
    back = pf.LoopLog.from_arrays(robot, log.q_ref, log.q, log.qd, log.tau, log.period,
                                  qd_ref=log.qd_ref, theta=log.theta)
    assert_same_log(back, log)
    ours, theirs = (pf.evaluate(x, robot, loop.hold_start).to_dict() for x in (back, log))
    for key, value in theirs.items():
        np.testing.assert_array_equal(ours[key], value, err_msg=key)
    bare = pf.LoopLog.from_arrays(robot, log.q_ref, log.q, log.qd, log.tau, log.period)
    assert not bare.theta.any() and not bare.qd_ref.any()
    with pytest.raises(ValueError, match=r"recorded run: qd: must be a 2-D array \(cycles x joints\), got 1"):
        pf.LoopLog.from_arrays(robot, log.q_ref, log.q, log.qd[:, 0], log.tau, log.period)
    with pytest.raises(ValueError, match=f"recorded run: tau: must be {log.size} x 3"):
        pf.LoopLog.from_arrays(robot, log.q_ref, log.q, log.qd, log.tau[:, :2], log.period)
    tau = log.tau.copy()
    tau[7, 2] = math.nan
    with pytest.raises(ValueError, match=r"recorded run: tau\[7, 2\]: must be finite, got nan"):
        pf.LoopLog.from_arrays(robot, log.q_ref, log.q, log.qd, tau, log.period)
    with pytest.raises(ValueError, match="recorded run: period: must be finite and > 0, got -0.001"):
        pf.LoopLog.from_arrays(robot, log.q_ref, log.q, log.qd, log.tau, -0.001)
