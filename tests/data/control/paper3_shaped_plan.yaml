# Loop config for psofnn_rt (paper3, 3 joints); every number reads back exactly, so the run is reproduced bit for bit.
plan:
  controller: pid
  reference: bspline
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
  kp: [95.2489027788982, 25.077332029155198, 59.7937574182441]
  ki: [182.2348446498442, 573.0418550996859, 122.36564532995178]
  kd: [3.3133060391424856, 7.647162513940068, 1.5388103814752108]
  derivative_cutoff_hz: 100
  gravity_feedforward: true
reference:
  type: bspline
  q0: [0, 0.3, -0.6]
  qf: [1, 0.9, -1.2]
  duration: 1.5
  interior:
    - [-0.020003019044963044, 0.30952517660585077, -0.5916610851563582]
    - [0.3394996082844096, 0.4802667065083794, -0.7946866727320416]
    - [0.724563735526534, 0.7327056782556676, -1.0282680027999358]
    - [0.8922691283909627, 0.8720082318746322, -1.1705225577611238]
