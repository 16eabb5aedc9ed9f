robots: [paper3]
moves:
  paper3: {q_start: [0, 0.3, -0.6], q_goal: [1.0, 0.9, -1.2], duration: 1.5, hold: 1.5}
  short: {q_start: [0, 0, 0], q_goal: [0.2, 0.1, -0.1], duration: 0.8}
methods: [pid, pso_nn, pid+bspline]
seeds: [0, 1, 2]
budgets:
  quick: {particles: 8, iterations: 20}
scenarios:
  nominal: {}
  heavy: {loop: {plant: {payload: 0.3}}}
robustness:
  none: {}
options: {family: {count: 2}}
held_out: default
