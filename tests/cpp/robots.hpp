#pragma once
// Robots shared by the tests: the presets and seeded random chains.
#include <random>
#include <string>

#include "psofnn/robot_model.hpp"

namespace psofnn::testing {

RobotModel paper3();
RobotModel arm7();
//! A random chain of `dof` joints (some prismatic when allow_prismatic), random DH rows and
//! random physically valid inertias.
RobotModel random_chain(std::mt19937_64& rng, int dof, DhConvention convention, bool allow_prismatic = true);
//! A random vector with entries in [-scale, scale].
VectorJ random_vector(std::mt19937_64& rng, int n, double scale);

}  // namespace psofnn::testing
