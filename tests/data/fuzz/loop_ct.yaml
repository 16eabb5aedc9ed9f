# Fuzzer seed: ct loop config of the paper3 scenario.
robot: robot_paper3.yaml
plant: {flexible: true, payload: 0.1, substeps: 1}
sensors: {noise: 2.0e-5, velocity_cutoff_hz: 200, seed: 1}
disturbances:
  seed: 2
  torques:
    - {type: sine, amplitude: 0.05, frequency_hz: 3, joint: all, start: 0, stop: 1.5}
    - {type: sine, amplitude: 0.02, frequency_hz: 7, joint: all, start: 0, stop: 1.5}
controller:
  type: computed_torque
  kp: [400, 400, 400]
  kd: [40, 40, 40]
  motor_kp: [40, 40, 10]
  motor_kd: [1.0, 1.0, 0.3]
reference: {type: quintic, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5}
period: 0.001
steps: 3000
