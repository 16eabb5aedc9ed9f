#pragma once
//! Built-in optimizer test functions (sphere, Rosenbrock, Rastrigin, Ackley, Griewank), each with an
//! optional shift of its minimum; evaluated allocation-free so the PSO can run them in parallel.
#include <Eigen/Core>
#include <string>
#include <utility>

#include "psofnn/common.hpp"

namespace psofnn {

enum class BenchmarkKind { Sphere, Rosenbrock, Rastrigin, Ackley, Griewank };

//! f(x) of one test function of any dimension, with minimum 0. Unshifted, the functions are the
//! textbook ones (minimum at the origin, Rosenbrock's at (1, ..., 1)); shifted, the minimum sits at
//! x = shift (f(x - shift), and Rosenbrock f(x - shift + 1)).
class BenchmarkFunction {
 public:
  //! An empty shift means none; otherwise x must have the shift's size.
  explicit BenchmarkFunction(BenchmarkKind kind, Eigen::VectorXd shift = Eigen::VectorXd());
  //! "sphere", "rosenbrock", "rastrigin", "ackley" or "griewank"; throws InvalidInputError otherwise.
  static BenchmarkFunction from_name(const std::string& name, Eigen::VectorXd shift = Eigen::VectorXd());

  BenchmarkKind kind() const { return kind_; }
  const std::string& name() const;
  const Eigen::VectorXd& shift() const { return shift_; }
  //! The usual search box per coordinate (lower, upper), e.g. (-5.12, 5.12) for Rastrigin.
  std::pair<double, double> domain() const;

  //! Throws InvalidInputError unless the function accepts points of this dimension.
  void check_dimension(Eigen::Index dimension) const;
  //! f(x); allocation-free. Call check_dimension first: a wrong size here is a precondition breach.
  double operator()(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  BenchmarkKind kind_;
  Eigen::VectorXd shift_;
};

}  // namespace psofnn
