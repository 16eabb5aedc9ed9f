"""Plan the paper3 move with PSO-NN on a small budget, compare it with the untuned PID baseline,
and save the plan for psofnn_rt."""
import os
import sys
import tempfile

import psofnn as pf

robot = pf.robots.paper3()
planner = pf.Planner(robot, method="pso_nn", particles=6, iterations=5, pso_seed=1)
move = pf.PAPER3_MOVE
plan = pf.plan_move(planner, move["q_start"], move["q_goal"], move["duration"], move["hold"], progress=False)
print(plan)
print(f"cost {plan.cost.total:.3f} (untuned PID: {plan.baseline_cost.total:.3f}), "
      f"best per iteration: {plan.history.round(3)}")
for name, metrics in (("PSO-NN", plan.metrics), ("untuned PID", plan.baseline)):
    print(f"{name:12s} RMS joint error [mrad] {(1e3 * metrics.rms_error).round(3)}, "
          f"jitter peak {metrics.jitter_peak_mm:.3f} mm, static tool error {metrics.static_error_mm:.3f} mm")
log = plan.simulate()
print(f"simulated {log.size} cycles; first fault: {log.first_fault.name.lower()}")
path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(tempfile.gettempdir(), "plan_paper3.yaml")
plan.save(path)
print(f"saved {path}; run it with: psofnn_rt {path}")
