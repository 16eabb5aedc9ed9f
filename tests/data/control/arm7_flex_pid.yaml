# arm7_flex (joints 1-5 elastic, 6-7 rigid) on the reproduce study's move in the planner's default
# scenario, under the untuned PID: its default gains at the start pose (6 Hz bandwidth, damping ratio
# 0.6, integral time 2 s).
robot: ../../../data/arm7_flex.yaml
plant: {flexible: true, payload: 0.1, substeps: 1}
sensors: {noise: 2.0e-5, velocity_cutoff_hz: 200, seed: 1}
disturbances:
  seed: 2
  torques:
    - {type: sine, amplitude: 0.05, frequency_hz: 3, joint: all, start: 0, stop: 1.5}
    - {type: sine, amplitude: 0.02, frequency_hz: 7, joint: all, start: 0, stop: 1.5}
controller:
  type: pid
  kp: [2677.66, 4013.23, 982.301, 1042.89, 157.085, 10.5194, 0.330483]
  ki: [1338.83, 2006.62, 491.15, 521.443, 78.5424, 5.25969, 0.165242]
  kd: [85.2327, 127.745, 31.2676, 33.1961, 5.00016, 0.334842, 0.0105196]
reference: {type: quintic, q0: [0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0], qf: [0.6, 0.8, 0.3, -0.8, 0.3, 0.5, 0.4], duration: 1.5}
period: 0.001
steps: 3000
# The hold's defaults (20 N m/rad, 1 N m s/rad) suit paper3's joints; this arm's hold uses the PID's
# gains but on the last wrist joint (2.3e-4 kg m^2), where they would let the loop's 0.05 N m
# disturbance swing it 0.16 rad: there 20 Hz, damping ratio 0.7.
safety:
  kp: [2677.66, 4013.23, 982.301, 1042.89, 157.085, 10.5194, 3.67]
  kd: [85.2327, 127.745, 31.2676, 33.1961, 5.00016, 0.334842, 0.041]
