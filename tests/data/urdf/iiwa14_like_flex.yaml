# The URDF arm with harmonic-drive-like joint flexibility: stiffness of the order the data sheets of
# such gears give (stated as estimates, not a measured arm), and tighter acceleration and jerk limits
# for the S-curve and the shaped references.
name: iiwa14_like_flex
urdf: iiwa14_like.urdf
base: iiwa_link_0
tip: tool_point
links:
  - {name: iiwa_link_1, stiffness: 15000, damping: 8, rotor_inertia: 0.6, qdd_max: 5, jerk_max: 50}
  - {name: iiwa_link_2, stiffness: 15000, damping: 8, rotor_inertia: 0.6, qdd_max: 5, jerk_max: 50}
  - {name: iiwa_link_3, stiffness: 8000, damping: 4, rotor_inertia: 0.3, qdd_max: 5, jerk_max: 50}
  - {name: iiwa_link_4, stiffness: 8000, damping: 4, rotor_inertia: 0.3, qdd_max: 5, jerk_max: 50}
  - {name: iiwa_link_5, stiffness: 4000, damping: 2, rotor_inertia: 0.1, qdd_max: 8, jerk_max: 80}
  - {name: iiwa_link_6, stiffness: 2000, damping: 1, rotor_inertia: 0.05, qdd_max: 8, jerk_max: 80}
  - {name: iiwa_link_7, stiffness: 2000, damping: 1, rotor_inertia: 0.05, qdd_max: 8, jerk_max: 80}
