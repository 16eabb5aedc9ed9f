# Loop config for psofnn_rt (paper3, 3 joints); every number reads back exactly, so the run is reproduced bit for bit.
plan:
  controller: pid
  reference: zvd
  tuned: true
robot:
  name: paper3
  convention: standard
  gravity: [0, 0, -9.81]
  tool: [0, 0, 0]
  links:
    - name: link1
      type: revolute
      a: 0
      alpha: 1.5707963267948966
      d: 0.14
      theta: 0
      mass: 0.46
      com: [0, -0.07, 0]
      inertia: [[0.0007513333333333335, 0, 0], [0, 1e-06, 0], [0, 0, 0.0007513333333333335]]
      q_min: -3.1
      q_max: 3.1
      qd_max: 3
      qdd_max: 20
      jerk_max: 400
      tau_max: 5
      stiffness: 40
      damping: 0.02
      rotor_inertia: 0.01
    - name: link2
      type: revolute
      a: 0.14
      alpha: 0
      d: 0
      theta: 0
      mass: 0.46
      com: [-0.07, 0, 0]
      inertia: [[1e-06, 0, 0], [0, 0.0007513333333333335, 0], [0, 0, 0.0007513333333333335]]
      q_min: -3.1
      q_max: 3.1
      qd_max: 3
      qdd_max: 20
      jerk_max: 400
      tau_max: 5
      stiffness: 30
      damping: 0.015
      rotor_inertia: 0.01
    - name: link3
      type: revolute
      a: 0.1
      alpha: 0
      d: 0
      theta: 0
      mass: 0.38
      com: [-0.05, 0, 0]
      inertia: [[1e-06, 0, 0], [0, 0.00031666666666666676, 0], [0, 0, 0.00031666666666666676]]
      q_min: -3.1
      q_max: 3.1
      qd_max: 3
      qdd_max: 20
      jerk_max: 400
      tau_max: 2
      stiffness: 8
      damping: 0.005
      rotor_inertia: 0.004
plant:
  flexible: true
  payload: 0.1
  coulomb_velocity: 0.001
  substeps: 1
  velocity_limit: 1000
  brake_frequency_hz: 50
sensors:
  link_noise: 2e-05
  motor_noise: 2e-05
  quantization: 0
  velocity_cutoff_hz: 200
  seed: 1
disturbances:
  seed: 2
  torques:
    - {type: sine, amplitude: 0.05, frequency_hz: 3, phase: 0, joint: all, start: 0, stop: 1.5, side: motor}
    - {type: sine, amplitude: 0.02, frequency_hz: 7, phase: 0, joint: all, start: 0, stop: 1.5, side: motor}
  payload_changes: []
faults: []
safety:
  mode: hold
  torque_tolerance: 1e-09
  joint_limit_margin: 0
  deflection_limit: 1.5
  stuck_time: 0.05
  stuck_torque: 0.5
  speed_limit: 8
  hold_speed_limit: 1
  hold_speed_time: 0.2
  hold_motion_limit: 0.5
  hold_motion_time: 2
  hold_growth_limit: 1.2
  hold_growth_time: 2
  tracking_limit: 1.5
  saturation_time: 0.2
  monitor_angle: 0.25
  monitor_speed: 1
  brake_delay: 2
period: 0.001
steps: 3001
hold_start: 1.5
controller:
  type: pid
  kp: [326.86634965430835, 70.96745926301583, 24.303843855370346]
  ki: [797.5828690266063, 157.7326034094249, 46.58824823696443]
  kd: [10.077438111854807, 5.565332326844396, 0.8220714215716634]
  derivative_cutoff_hz: 100
  gravity_feedforward: true
reference:
  type: shaped
  frequency_hz: 7.024656994789611
  damping_ratio: 0.011423998263247205
  base:
    type: quintic
    q0: [0, 0.3, -0.6]
    qf: [1, 0.9, -1.2]
    duration: 1.3576350046703016
