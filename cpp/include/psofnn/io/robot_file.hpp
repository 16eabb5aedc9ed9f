#pragma once
//! Robot files: the YAML robot file (read and written here) and URDF chains (read only).
//!
//! A robot file has one of three forms (docs/file-formats.md):
//! - DH rows: name, convention (standard | modified), gravity [3], tool [3] and links, a list of maps
//!   with a, alpha, d, theta, type (revolute | prismatic), mass, com [3], inertia [3][3], q_min, q_max,
//!   qd_max, qdd_max, jerk_max, tau_max, stiffness, damping, rotor_inertia;
//! - joint frames: the same without convention, each link's a, alpha, d, theta, type replaced by a
//!   `joint` map (type, pre_rotation [3][3], pre_translation [3], post_rotation, post_translation,
//!   offset); write_robot gives every model not built from DH rows this form;
//! - a URDF reference: urdf (the path, relative to the robot file), base, tip, optional name, gravity,
//!   tool and links, one overlay per movable joint with the limit and flexibility keys above.
#include <string>
#include <string_view>
#include <vector>

#include "psofnn/io/yaml.hpp"
#include "psofnn/model/robot_model.hpp"

namespace psofnn::io {

//! A robot from the map at `key`; errors name the key path (e.g. "robot.links[1].mass"). A URDF
//! reference is resolved against `base_dir` (the working directory when empty); `dropped`, when
//! given, receives the URDF links left out of the chain (see parse_urdf).
RobotModel read_robot(const Key& key, const std::string& base_dir = "", std::vector<std::string>* dropped = nullptr);
//! A robot from robot file text; errors start with `source`.
RobotModel parse_robot(std::string_view text, std::string_view source = "<string>", const std::string& base_dir = "",
                       std::vector<std::string>* dropped = nullptr);
//! A robot from a robot file (a URDF it refers to is found relative to the file).
RobotModel load_robot(const std::string& path, std::vector<std::string>* dropped = nullptr);

//! The robot file map that read_robot reads back to the same model, bit for bit: DH rows for a model
//! built from them, joint frames for any other.
YAML::Node write_robot(const RobotModel& model);
//! write_robot as text.
std::string robot_to_yaml(const RobotModel& model);

//! Deepest element nesting a URDF may have.
constexpr int kMaxUrdfDepth = 64;

//! The URDF chain from link `base` to link `tip`, fixed joints merged into their parent link (mass,
//! centre of mass and rotational inertia, also of massless links); fixed joints after the last
//! movable one place the tool point. Links that branch off the chain below the base (a gripper's
//! fingers, a second arm on a moving link) are left out with their mass; `dropped`, when given,
//! receives their names, each branch's root first.
RobotModel parse_urdf(std::string_view xml, const std::string& base, const std::string& tip,
                      std::string_view source = "<string>", std::vector<std::string>* dropped = nullptr);
RobotModel load_urdf(const std::string& path, const std::string& base, const std::string& tip,
                     std::vector<std::string>* dropped = nullptr);

}  // namespace psofnn::io
