#pragma once
//! Built-in optimizer test functions (sphere, ellipsoid, Rosenbrock, Rastrigin, Ackley, Griewank,
//! Schwefel, Levy), each with an optional shift of its minimum and rotation of its axes; evaluated
//! allocation-free so the PSO can run them in parallel.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "psofnn/common.hpp"

namespace psofnn {

enum class BenchmarkKind { Sphere, Rosenbrock, Rastrigin, Ackley, Griewank, Ellipsoid, Schwefel, Levy };

//! f(x) of one test function of any dimension, with minimum 0.
//!
//! Plain, the functions are the textbook ones: minimum at the origin, Rosenbrock's and Levy's at
//! (1, ..., 1), Schwefel's at (420.9687..., ...). With a shift o and/or a rotation R (orthogonal)
//! the textbook function is evaluated at z = R (x - o) + x*, x* its textbook minimum, so the minimum
//! sits at x = o (the origin without a shift). Ellipsoid: sum 10^(6 i / (d - 1)) z_i^2. Schwefel is
//! the bounded form of CEC 2014 (418.9829 d - sum g(z_i), g quadratically penalized where |z_i| >
//! 500, so a rotated point outside the box is no better). Levy: w = 1 + (z - 1) / 4,
//! sin^2(pi w_1) + sum (w_i - 1)^2 (1 + 10 sin^2(pi w_i + 1)) + (w_d - 1)^2 (1 + sin^2(2 pi w_d)).
class BenchmarkFunction {
 public:
  //! Largest dimension of a rotated function (its rotated point lives on the stack).
  static constexpr Eigen::Index kMaxRotatedDimension = 1024;

  //! An empty shift or rotation means none; otherwise x must have their size, and the rotation
  //! must be square and orthogonal (|R^T R - I| <= 1e-9).
  explicit BenchmarkFunction(BenchmarkKind kind, Eigen::VectorXd shift = Eigen::VectorXd(),
                             Eigen::MatrixXd rotation = Eigen::MatrixXd());
  //! One of names(); throws InvalidInputError otherwise.
  static BenchmarkFunction from_name(const std::string& name, Eigen::VectorXd shift = Eigen::VectorXd(),
                                     Eigen::MatrixXd rotation = Eigen::MatrixXd());
  //! The shifted and rotated instance number `seed` in `dimension` dimensions: every shift
  //! coordinate uniform in the central 80 % of domain(), the rotation uniform over the orthogonal
  //! matrices (Householder QR of a matrix of standard normals, signs fixed by R's diagonal:
  //! Mezzadri 2007), all drawn from SplitMix64 streams of the seed (normals by Box-Muller), so an
  //! instance depends only on its seed (and on libm's log and cos to the last bit).
  static BenchmarkFunction shifted_rotated(BenchmarkKind kind, Eigen::Index dimension, std::uint64_t seed);
  //! "sphere", "rosenbrock", "rastrigin", "ackley", "griewank", "ellipsoid", "schwefel", "levy".
  static const std::vector<std::string>& names();

  BenchmarkKind kind() const { return kind_; }
  const std::string& name() const;
  const Eigen::VectorXd& shift() const { return shift_; }
  const Eigen::MatrixXd& rotation() const { return rotation_; }
  //! The usual search box per coordinate (lower, upper), e.g. (-5.12, 5.12) for Rastrigin.
  std::pair<double, double> domain() const;

  //! Throws InvalidInputError unless the function accepts points of this dimension.
  void check_dimension(Eigen::Index dimension) const;
  //! f(x); allocation-free. Call check_dimension first: a wrong size here is a precondition breach.
  double operator()(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  // The textbook function at z (already shifted, rotated and moved to its textbook minimum).
  double textbook(const double* z, Eigen::Index n) const;

  BenchmarkKind kind_;
  Eigen::VectorXd shift_;
  Eigen::MatrixXd rotation_;
  Eigen::VectorXd rotated_shift_;  // R o, so that z = R x - R o + x* needs no temporary
};

}  // namespace psofnn
