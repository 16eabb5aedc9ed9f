# The KUKA LBR iiwa URDF that PyBullet ships (pybullet_data/kuka_iiwa/model.urdf, unchanged; its
# BSD licence is in its header; its inertias are that file's, not KUKA's) made flexible and given the
# data sheet's speed limits and acceleration and jerk limits for the S-curve and shaped references.
# The joint flexibility is the same estimate as iiwa14_like_flex.yaml's, not a measured arm.
name: kuka_lbr_iiwa_flex
urdf: kuka_lbr_iiwa.urdf
base: lbr_iiwa_link_0
tip: lbr_iiwa_link_7
tool: [0.0, 0.0, 0.1]
links:
  - {name: lbr_iiwa_link_1, stiffness: 15000, damping: 8, rotor_inertia: 0.6, qd_max: 1.48, qdd_max: 5, jerk_max: 50}
  - {name: lbr_iiwa_link_2, stiffness: 15000, damping: 8, rotor_inertia: 0.6, qd_max: 1.48, qdd_max: 5, jerk_max: 50}
  - {name: lbr_iiwa_link_3, stiffness: 8000, damping: 4, rotor_inertia: 0.3, qd_max: 1.75, qdd_max: 5, jerk_max: 50}
  - {name: lbr_iiwa_link_4, stiffness: 8000, damping: 4, rotor_inertia: 0.3, qd_max: 1.31, qdd_max: 5, jerk_max: 50}
  - {name: lbr_iiwa_link_5, stiffness: 4000, damping: 2, rotor_inertia: 0.1, qd_max: 2.27, qdd_max: 8, jerk_max: 80}
  - {name: lbr_iiwa_link_6, stiffness: 2000, damping: 1, rotor_inertia: 0.05, qd_max: 2.36, qdd_max: 8, jerk_max: 80}
  - {name: lbr_iiwa_link_7, stiffness: 2000, damping: 1, rotor_inertia: 0.05, qd_max: 2.36, qdd_max: 8, jerk_max: 80}
