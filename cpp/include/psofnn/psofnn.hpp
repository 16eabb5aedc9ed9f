#pragma once
//! Umbrella header: everything psofnn offers.
#include "psofnn/common.hpp"
#include "psofnn/dynamics.hpp"
#include "psofnn/kinematics.hpp"
#include "psofnn/robot_model.hpp"
#include "psofnn/trajectory.hpp"
