robot: paper3
move: {q_start: [0, 0.3, -0.6], q_goal: [1.0, 0.9, -1.2], duration: 1.5, hold: 1.5}
options: {method: pso_nn, particles: 30, iterations: 100, loop: {plant: {payload: 0.1}}, weights: {jitter_peak: 1.0}}
out: plan.yaml
