"""A URDF arm end to end: the Franka Emika Panda of examples/panda (the URDF PyBullet ships, and a
robot file that makes its joints elastic and gives the acceleration and jerk limits the URDF lacks),
planned with PSO-NN and three baselines on a small budget, the PSO-NN plan saved, shown and run in
psofnn_rt, whose log is the Python loop's bit for bit. The budget is far too small to compare the
methods: it shows the pipeline."""
import pathlib
import shutil
import subprocess
import sys
import tempfile

import numpy as np

import psofnn as pf
from psofnn import show

HERE = pathlib.Path(__file__).resolve().parent / "panda"
robot = pf.Robot.from_yaml(HERE / "panda_flex.yaml")  # a ModelWarning names the fingers it leaves out
print(f"{robot.name}: {robot.dof} joints, tool point {robot.tool} m in the last joint frame, "
      f"joint stiffness {robot.flexibility['stiffness']} N m/rad")

ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
move = {"q_start": ready, "q_goal": ready + [0.4, 0.3, -0.3, 0.4, 0.3, -0.3, 0.4], "duration": 1.2, "hold": 0.3}
plans = {}
for method in ("pso_nn", "pid", "scurve", "zvd"):
    planner = pf.Planner(robot, method=method, particles=4, iterations=3, pso_seed=1)
    plans[method] = pf.plan_move(planner, **move, progress=False)
    m, log = plans[method].metrics, plans[method].simulate()
    print(f"{method:8s} cost {plans[method].cost.total:8.3f}  tool RMS {m.tool_rms_mm:7.3f} mm  "
          f"vibration peak {m.jitter_peak_mm:7.3f} mm  first fault: {log.first_fault.name.lower()}")

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="plan_panda_"))
out.mkdir(parents=True, exist_ok=True)
path = out / "plan_panda.yaml"
plans["pso_nn"].save(path)  # self-contained: the URDF arm is written as joint frames
figures = show.show(path, out=out)
print(f"saved {path}; figures {', '.join(sorted(pathlib.Path(figures[k]).name for k in show.FILES))}")

# psofnn_rt, installed beside this Python's psofnn command, runs the saved plan with no Python.
rt = pathlib.Path(sys.executable).with_name("psofnn_rt")
rt = str(rt) if rt.is_file() else shutil.which("psofnn_rt")
if rt is None:
    sys.exit("psofnn_rt not found (pip install the package, or build it with make cpp)")
subprocess.run([rt, str(path), "--csv", str(out / "log.csv")], check=True, stdout=subprocess.DEVNULL)
rt_log, python_log = pf.LoopLog.from_csv(out / "log.csv"), pf.Plan.load(path).simulate()
same = all(np.array_equal(getattr(rt_log, f), getattr(python_log, f)) for f in ("t", "q", "theta", "tau", "tool"))
print(f"psofnn_rt: {rt_log.size} cycles, {'the same log as' if same else 'NOT the same log as'} the Python loop")
sys.exit(0 if same else 1)
