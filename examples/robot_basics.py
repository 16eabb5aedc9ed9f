"""Load the paper's 3-DOF arm, then query kinematics and dynamics (single states and batches)."""
import numpy as np

import psofnn as pf

robot = pf.robots.paper3()
print(robot)
q = np.array([0.0, 0.3, -0.6])
qd = np.array([0.5, -0.2, 0.1])
qdd = np.array([1.0, 0.0, -1.0])

print("tool pose:\n", robot.fk(q))
print("link ends [m]:\n", robot.link_positions(q))
print("jacobian:\n", robot.jacobian(q))
tau = robot.inverse_dynamics(q, qd, qdd)
print("inverse dynamics tau [N m]:", tau)
print("forward dynamics qdd:", robot.forward_dynamics(q, qd, tau))

# A batch: one state per row, no Python loop.
states = np.linspace(q, q + 0.5, 100)
print("gravity torques along a path:", robot.gravity_torques(states).shape)
q_goal = robot.ik(robot.fk(np.array([1.0, 0.9, -1.2])), q)
print("IK of the goal pose:", q_goal)
