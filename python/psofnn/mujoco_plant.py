"""MuJoCo as an independent plant: an MJCF model built from a psofnn robot, and a robot object for
``ControlLoop(..., hardware=...)`` that MuJoCo integrates (the ``[mujoco]`` extra).

The model is the plant's reduced flexible-joint (Spong) model in MuJoCo's terms: each link turns on a
hinge of its own body; a flexible joint's rotor turns on a hinge of a second, massless body on the
previous link, with its inertia B as the hinge's armature, and a fixed tendon theta - q of stiffness K
and damping D couples it to the link, so the spring acts at every RK4 stage; a rigid joint's rotor
inertia is its link hinge's armature. The payload is a point mass at the tool point. Each link's body
frame is psofnn's link frame, its joint axis found from the robot's own kinematics, so every robot
file form (DH rows, joint frames, a URDF) gives the same model. Contacts and joint limits are off:
psofnn's plant has neither. Docs: docs/tutorial.md, "MuJoCo as the plant".
"""
import math
import xml.etree.ElementTree as ET

import numpy as np
import yaml

__all__ = ["mjcf", "MujocoRobot"]

#: The mass and inertia of a rotor body, which MuJoCo needs above zero [kg, kg m^2]: a 1e-14 share of
#: the lightest link's, below what the comparisons can see.
_ROTOR_MASS = 1e-14


def _mujoco():
    try:
        import mujoco
    except ImportError as e:  # the extra is not installed
        raise ImportError("psofnn.mujoco_plant needs MuJoCo: pip install 'psofnn[mujoco]'") from e
    return mujoco


def _numbers(values):
    return " ".join(repr(float(v)) for v in np.ravel(values))


def _quat(rotation):
    q = np.zeros(4)
    _mujoco().mju_mat2Quat(q, np.ascontiguousarray(rotation, dtype=float).ravel())
    return q


def _joint_frames(robot):
    """Per link: its frame in the previous one at q = 0 (rotation, translation), and its joint's kind,
    axis and a point on the axis in its own frame, from the robot's kinematics (exact to round-off)."""
    n = robot.dof
    frames = []
    for i in range(n):
        zero = np.zeros(n)
        turned = zero.copy()
        turned[i] = math.pi / 2

        def local(q):
            return np.linalg.solve(robot.link_pose(q, i), robot.link_pose(q, i + 1))

        t0 = local(zero)
        moved = np.linalg.solve(t0, local(turned))  # the joint's motion in the link's frame at q = 0
        rotation, shift = moved[:3, :3], moved[:3, 3]
        if np.allclose(rotation, np.eye(3), atol=1e-12):  # prismatic: a pure translation along the axis
            kind, axis, point = "slide", shift / np.linalg.norm(shift), np.zeros(3)
        else:
            kind = "hinge"
            axis = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                             rotation[1, 0] - rotation[0, 1]])
            axis /= np.linalg.norm(axis)
            # (I - R) p = shift has the axis as its null space: the least-squares point on the axis.
            point = np.linalg.lstsq(np.eye(3) - rotation, shift, rcond=None)[0]
            point -= axis * axis.dot(point)
        frames.append((t0[:3, :3], t0[:3, 3], kind, axis, point))
    return frames


def mjcf(robot, payload=0.0):
    """The MJCF text of ``robot`` (a psofnn.Robot) with a point ``payload`` [kg] at its tool point; the
    time step is set by each MujocoRobot.write. Motor-side friction has no counterpart here."""
    if not (math.isfinite(payload) and payload >= 0.0):
        raise ValueError(f"mjcf: payload: must be finite and >= 0, got {payload!r}")
    links = yaml.safe_load(robot.to_yaml())["links"]
    flex = robot.flexibility
    tau_max = robot.limits["tau_max"]
    root = ET.Element("mujoco", model=robot.name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="false", inertiafromgeom="false",
                  balanceinertia="false", boundmass="0", boundinertia="0")
    option = ET.SubElement(root, "option", integrator="RK4", gravity=_numbers(robot.gravity))
    ET.SubElement(option, "flag", contact="disable", constraint="disable")
    world = ET.SubElement(root, "worldbody")
    tendons, actuators = ET.SubElement(root, "tendon"), ET.SubElement(root, "actuator")
    parent = world
    for i, (link, (rotation, translation, kind, axis, point)) in enumerate(zip(links, _joint_frames(robot))):
        flexible = flex["stiffness"][i] > 0.0
        placement = {"pos": _numbers(translation), "quat": _numbers(_quat(rotation))}
        body = ET.SubElement(parent, "body", name=f"link{i}", **placement)
        inertia = np.asarray(link["inertia"], dtype=float)
        ET.SubElement(body, "inertial", pos=_numbers(link["com"]), mass=repr(float(link["mass"])),
                      fullinertia=_numbers([inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                            inertia[0, 1], inertia[0, 2], inertia[1, 2]]))
        joint = {"type": kind, "axis": _numbers(axis), "pos": _numbers(point), "limited": "false"}
        ET.SubElement(body, "joint", name=f"q{i}",
                      armature=repr(0.0 if flexible else float(flex["rotor_inertia"][i])), **joint)
        driven = f"q{i}"
        if flexible:
            rotor = ET.SubElement(parent, "body", name=f"rotor{i}", **placement)
            ET.SubElement(rotor, "inertial", pos=_numbers(point), mass=repr(_ROTOR_MASS),
                          diaginertia=_numbers([_ROTOR_MASS] * 3))
            ET.SubElement(rotor, "joint", name=f"theta{i}", armature=repr(float(flex["rotor_inertia"][i])), **joint)
            spring = ET.SubElement(tendons, "fixed", name=f"spring{i}", stiffness=repr(float(flex["stiffness"][i])),
                                   damping=repr(float(flex["damping"][i])), springlength="0 0")
            ET.SubElement(spring, "joint", joint=f"theta{i}", coef="1")
            ET.SubElement(spring, "joint", joint=f"q{i}", coef="-1")
            driven = f"theta{i}"
        limit = float(tau_max[i])
        motor = {"joint": driven, "gear": "1"}
        if math.isfinite(limit):
            motor.update(ctrllimited="true", ctrlrange=f"{-limit!r} {limit!r}")
        ET.SubElement(actuators, "motor", name=f"motor{i}", **motor)
        parent = body
    if payload > 0.0:
        tool = ET.SubElement(parent, "body", name="payload", pos=_numbers(robot.tool))
        ET.SubElement(tool, "inertial", pos="0 0 0", mass=repr(float(payload)), diaginertia="0 0 0")
    return ET.tostring(root, encoding="unicode")


class MujocoRobot:
    """``robot`` (a psofnn.Robot) simulated by MuJoCo, for ``ControlLoop(..., hardware=MujocoRobot(robot))``:
    reset, read (link and motor encoders, exact), write (torques saturated at tau_max, holding brakes)
    and state. ``model`` and ``data`` are MuJoCo's. An engaged brake holds the motor angle (a rigid
    joint's link angle) like psofnn's plant: a critically damped spring of ``brake_frequency_hz`` on the
    rotor's inertia to the angle it engaged at, slipping beyond ``brake_torque`` (default 2 tau_max),
    but evaluated once per step, not per RK4 stage."""

    def __init__(self, robot, payload=0.0, brake_frequency_hz=50.0, brake_torque=None):
        self._mj = mujoco = _mujoco()
        self.robot, self.payload = robot, float(payload)
        self.model = mujoco.MjModel.from_xml_string(mjcf(robot, payload))
        self.data = mujoco.MjData(self.model)
        n = robot.dof
        self._flexible = robot.flexibility["stiffness"] > 0.0
        self._link = np.array([self.model.joint(f"q{i}").qposadr[0] for i in range(n)])
        self._motor = np.array([self.model.joint(f"theta{i}" if self._flexible[i] else f"q{i}").qposadr[0]
                                for i in range(n)])
        self._motor_dof = np.array([self.model.joint(f"theta{i}" if self._flexible[i] else f"q{i}").dofadr[0]
                                    for i in range(n)])
        self._link_dof = np.array([self.model.joint(f"q{i}").dofadr[0] for i in range(n)])
        tau_max = robot.limits["tau_max"]
        self._brake_torque = 2.0 * tau_max if brake_torque is None else np.asarray(brake_torque, dtype=float)
        self._omega = 2.0 * math.pi * brake_frequency_hz
        self._brake_k, self._brake_c = np.zeros(n), np.zeros(n)
        self._braked = np.zeros(n, dtype=bool)
        self._anchor = np.zeros(n)

    def reset(self, q_start):
        """At rest at link angles ``q_start`` [rad], each spring deflected to carry gravity."""
        mujoco = self._mj
        mujoco.mj_resetData(self.model, self.data)
        q = np.asarray(q_start, dtype=float)
        stiffness = self.robot.flexibility["stiffness"]
        gravity = self.robot.with_payload(self.payload).gravity_torques(q)
        self.data.qpos[self._link] = q
        self.data.qpos[self._motor] = np.where(self._flexible, q + gravity / np.where(self._flexible, stiffness, 1.0), q)
        mujoco.mj_forward(self.model, self.data)
        self._braked[:] = False
        return self.read(0.0)

    def read(self, t):
        return self.data.qpos[self._link].copy(), self.data.qpos[self._motor].copy()

    def write(self, t, period, tau, brake):
        mujoco = self._mj
        for j in np.flatnonzero(np.asarray(brake) & ~self._braked):
            self._engage(j)
        self.data.qfrc_applied[:] = 0.0
        for j in np.flatnonzero(self._braked):
            angle, speed = self.data.qpos[self._motor[j]], self.data.qvel[self._motor_dof[j]]
            hold = -self._brake_k[j] * (angle - self._anchor[j]) - self._brake_c[j] * speed
            limit = self._brake_torque[j]
            if abs(hold) > limit:  # slips: the anchor follows so that the spring asks the rated torque
                hold = math.copysign(limit, hold)
                self._anchor[j] = angle + (hold + self._brake_c[j] * speed) / self._brake_k[j]
            self.data.qfrc_applied[self._motor_dof[j]] = hold
        self.model.opt.timestep = period
        self.data.ctrl[:] = tau
        mujoco.mj_step(self.model, self.data)

    def state(self):
        q, theta = self.read(0.0)
        return q, self.data.qvel[self._link_dof].copy(), theta

    def _engage(self, j):
        """The brake's spring on the inertia it holds: the rotor's, or a rigid joint's least, 1 / (M^-1)_jj."""
        if self._flexible[j]:
            inertia = self.robot.flexibility["rotor_inertia"][j]
        else:
            mass = np.zeros((self.model.nv, self.model.nv))
            self._mj.mj_fullM(self.model, self.data, mass)
            inertia = 1.0 / np.linalg.inv(mass)[self._motor_dof[j], self._motor_dof[j]]
        self._brake_k[j], self._brake_c[j] = inertia * self._omega ** 2, 2.0 * inertia * self._omega
        self._braked[j] = True
        self._anchor[j] = self.data.qpos[self._motor[j]]
