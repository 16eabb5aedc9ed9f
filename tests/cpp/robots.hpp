#pragma once
// Robots shared by the tests: the presets and seeded random chains.
#include <functional>
#include <initializer_list>
#include <random>
#include <string>

#include "psofnn/model/robot_model.hpp"

namespace psofnn::testing {

RobotModel paper3();
RobotModel arm7();
//! A random chain of `dof` joints (some prismatic when allow_prismatic), random DH rows and
//! random physically valid inertias.
RobotModel random_chain(std::mt19937_64& rng, int dof, DhConvention convention, bool allow_prismatic = true);
//! Calls check(chain) on `trials` random chains drawn from rng, trial t with first_dof + t % dof_count
//! joints, standard DH on even trials and modified DH on odd ones.
void for_random_chains(std::mt19937_64& rng, int trials, int first_dof, int dof_count,
                       const std::function<void(const RobotModel&)>& check);
//! A joint vector from a list, e.g. vec({0.0, 0.3, -0.6}).
VectorJ vec(std::initializer_list<double> values);
//! A random vector with entries in [-scale, scale].
VectorJ random_vector(std::mt19937_64& rng, int n, double scale);
//! A random vector with entries drawn uniformly from [lo, hi).
Eigen::VectorXd uniform_vector(std::mt19937_64& rng, Eigen::Index n, double lo, double hi);

}  // namespace psofnn::testing
