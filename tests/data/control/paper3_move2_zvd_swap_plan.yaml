# Loop config for psofnn_rt (paper3, 3 joints); every number reads back exactly, so the run is reproduced bit for bit.
plan:
  controller: pid
  reference: zvd
  tuned: true
  tuning_scenarios:
    - {name: nominal, ripple_scale: 1, ripple_phase: 0, ripple_frequency_scale: 1, extra_hold: 0}
    - {name: tuning_1, payload: 0.1631577956229287, stiffness_scale: [1.1347903608677932, 0.8852242843103554, 1.1175739530137427], damping_scale: [0.7988900942426508, 0.7385652109527601, 1.2827660863720118], viscous_friction: [0.004503552382298542, 0.001285790343819985, 0.003589528423245017], ripple_scale: 1.2557450347400967, ripple_phase: 0.15109298352564238, ripple_frequency_scale: 0.9794890908831468, sensor_seed: 18069054, extra_hold: 0}
    - {name: tuning_2, payload: 0.1748252558563625, stiffness_scale: [0.9412015493277451, 1.1485785480335993, 1.148095818463834], damping_scale: [1.3065797576545708, 0.8873279543926398, 1.1343931029009964], viscous_friction: [0.001461597448045003, 0.00021610612663634625, 0.0001672414783928318], ripple_scale: 0.6236808933770664, ripple_phase: -0.520367002150671, ripple_frequency_scale: 0.9734212846104235, sensor_seed: 490155568, extra_hold: 0}
    - {name: tuning_3, payload: 0.15004470982572904, stiffness_scale: [1.0426389996595264, 1.00001956387531, 0.8553437265648229], damping_scale: [0.889596103158643, 1.1921630697889294, 1.0037506655967758], viscous_friction: [0.0044978205105148435, 0.0033468268538325535, 0.0013984081928726847], ripple_scale: 0.6612446665770786, ripple_phase: 0.447388399951578, ripple_frequency_scale: 0.9287757404971057, sensor_seed: 608007670, extra_hold: 0}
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
  payload_changes:
    - {time: 2, mass: 0.3}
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
steps: 12001
hold_start: 1.5
controller:
  type: pid
  kp: [69.71679667456094, 14.790338814460139, 28.46501250051945]
  ki: [1016.2764699329075, 342.99013870464705, 144.97114180293264]
  kd: [3.055243514425818, 3.9933756275127594, 0.1705614599779741]
  derivative_cutoff_hz: 100
  gravity_feedforward: true
reference:
  type: shaped
  frequency_hz: 6.118434932405531
  damping_ratio: 0.010051953900010695
  base:
    type: quintic
    q0: [0.5, 0.6, -0.9]
    qf: [-0.4, 0.2, -0.3]
    duration: 1.3365512527687722
