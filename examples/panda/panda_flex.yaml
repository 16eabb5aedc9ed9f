# The Franka Emika Panda URDF that PyBullet ships (pybullet_data/franka_panda/panda.urdf, unchanged;
# Apache 2.0, LICENSE.txt beside it; its inertias are that file's, not Franka's) with elastic joints.
# The stiffness, damping and reflected rotor inertia are of the order that data sheets of harmonic
# drives of this size give (joints 1-4: a larger gear, 5-7: a smaller one); they are stated
# estimates, not measured on a Panda. The acceleration and jerk limits are the ones Franka documents
# for planned motions, halved for these elastic joints. The tool point is the URDF's grasp target.
name: panda_flex
urdf: panda.urdf
base: panda_link0
tip: panda_grasptarget
links:
  - {stiffness: 8000, damping: 4, rotor_inertia: 0.4, qdd_max: 7.5, jerk_max: 3750}
  - {stiffness: 8000, damping: 4, rotor_inertia: 0.4, qdd_max: 3.75, jerk_max: 1875}
  - {stiffness: 8000, damping: 4, rotor_inertia: 0.4, qdd_max: 5, jerk_max: 2500}
  - {stiffness: 8000, damping: 4, rotor_inertia: 0.4, qdd_max: 6.25, jerk_max: 3125}
  - {stiffness: 2500, damping: 1, rotor_inertia: 0.05, qdd_max: 7.5, jerk_max: 3750}
  - {stiffness: 2500, damping: 1, rotor_inertia: 0.05, qdd_max: 10, jerk_max: 5000}
  - {stiffness: 2500, damping: 1, rotor_inertia: 0.05, qdd_max: 10, jerk_max: 5000}
