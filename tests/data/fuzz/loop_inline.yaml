# Fuzzer seed: an inline robot, a fault, the safety keys and a shaped B-spline reference.
robot:
  name: paper3
  convention: standard
  gravity: [0.0, 0.0, -9.81]
  tool: [0.0, 0.0, 0.0]
  links:
  - name: link1
    type: revolute
    a: 0.0
    alpha: 1.5707963267948966
    d: 0.14
    theta: 0.0
    mass: 0.46
    com: [0.0, -0.07, 0.0]
    inertia:
    - [0.0007513333333333335, 0.0, 0.0]
    - [0.0, 1e-06, 0.0]
    - [0.0, 0.0, 0.0007513333333333335]
    q_min: -3.1
    q_max: 3.1
    qd_max: 3.0
    qdd_max: 20.0
    jerk_max: 400.0
    tau_max: 5.0
    stiffness: 40.0
    damping: 0.02
    rotor_inertia: 0.01
  - name: link2
    type: revolute
    a: 0.14
    alpha: 0.0
    d: 0.0
    theta: 0.0
    mass: 0.46
    com: [-0.07, 0.0, 0.0]
    inertia:
    - [1e-06, 0.0, 0.0]
    - [0.0, 0.0007513333333333335, 0.0]
    - [0.0, 0.0, 0.0007513333333333335]
    q_min: -3.1
    q_max: 3.1
    qd_max: 3.0
    qdd_max: 20.0
    jerk_max: 400.0
    tau_max: 5.0
    stiffness: 30.0
    damping: 0.015
    rotor_inertia: 0.01
  - name: link3
    type: revolute
    a: 0.1
    alpha: 0.0
    d: 0.0
    theta: 0.0
    mass: 0.38
    com: [-0.05, 0.0, 0.0]
    inertia:
    - [1e-06, 0.0, 0.0]
    - [0.0, 0.00031666666666666676, 0.0]
    - [0.0, 0.0, 0.00031666666666666676]
    q_min: -3.1
    q_max: 3.1
    qd_max: 3.0
    qdd_max: 20.0
    jerk_max: 400.0
    tau_max: 2.0
    stiffness: 8.0
    damping: 0.005
    rotor_inertia: 0.004
plant: {flexible: true, payload: 0.1, substeps: 1}
sensors: {noise: 2.0e-05, velocity_cutoff_hz: 200, seed: 1}
disturbances:
  seed: 2
  torques:
  - {type: sine, amplitude: 0.05, frequency_hz: 3, joint: all, start: 0, stop: 1.5}
  - {type: sine, amplitude: 0.02, frequency_hz: 7, joint: all, start: 0, stop: 1.5}
controller:
  type: pid
  kp: [40, 40, 10]
  ki: [20, 20, 5]
  kd: [1.0, 1.0, 0.3]
reference:
  type: shaped
  frequency_hz: 4.0
  damping_ratio: 0.05
  base:
    type: bspline
    q0: [0, 0.3, -0.6]
    qf: [1.0, 0.9, -1.2]
    duration: 1.0
    interior:
    - [0.2, 0.4, -0.7]
period: 0.001
steps: 3000
faults:
- {type: sensor_nan, encoder: link, joint: 1, start: 0.05, stop: 0.06}
safety: {mode: hold, kp: 20, kd: 1}
plan: {controller: pid, reference: quintic, tuned: true}
