# Fuzzer seed: the paper3 robot file.
# The paper's 3-DOF arm (docs/design.md §5): uniform rods, harmonic-drive-like joint flexibility, torque limits (5, 5, 2) N m.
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
    inertia: [[0.0007513333333333335, 0.0, 0.0], [0.0, 1e-06, 0.0], [0.0, 0.0, 0.0007513333333333335]]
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
    inertia: [[1e-06, 0.0, 0.0], [0.0, 0.0007513333333333335, 0.0], [0.0, 0.0, 0.0007513333333333335]]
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
    inertia: [[1e-06, 0.0, 0.0], [0.0, 0.00031666666666666676, 0.0], [0.0, 0.0, 0.00031666666666666676]]
    q_min: -3.1
    q_max: 3.1
    qd_max: 3.0
    qdd_max: 20.0
    jerk_max: 400.0
    tau_max: 2.0
    stiffness: 8.0
    damping: 0.005
    rotor_inertia: 0.004
