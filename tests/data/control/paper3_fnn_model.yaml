# paper3_fnn.yaml with every addition of the motor-side law: the flatness feed-forward through the
# spring, joint-torque feedback and an online payload estimate (the plant carries 0.1 kg), and one
# network per joint instead of the paper's coupled one.
robot: ../../../data/paper3.yaml
plant: {flexible: true, payload: 0.1, substeps: 1}
sensors: {noise: 2.0e-5, velocity_cutoff_hz: 200, seed: 1}
disturbances:
  seed: 2
  torques:
    - {type: sine, amplitude: 0.05, frequency_hz: 3, joint: all, start: 0, stop: 1.5}
    - {type: sine, amplitude: 0.02, frequency_hz: 7, joint: all, start: 0, stop: 1.5}
controller:
  type: fnn
  kp: [40, 40, 10]
  kd: [1.0, 1.0, 0.3]
  learning_rate: 0.001
  flatness_feedforward: true
  torque_kp: [0.5, 0.5, 0.5]
  torque_kd: [0.005, 0.005, 0.002]
  payload_estimate: true
  payload_rate: 2
  payload_max: 0.5
  network: {rules: 5, seed: 3, error_range: 0.02, rate_range: 0.2, per_joint: true}
reference: {type: quintic, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5}
period: 0.001
steps: 3000
