#pragma once
//! The clamped quintic B-spline whose interior control points reshape a move.
#include <memory>
#include <string>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! A B-spline move's spec.
struct BSplineSpec {
  static constexpr const char* kType = "bspline";  //!< the spec's name (reference.type)

  Eigen::VectorXd q0;        //!< start [rad or m]
  Eigen::VectorXd qf;        //!< goal [rad or m]
  double duration = 0.0;     //!< [s]
  Eigen::MatrixXd interior;  //!< k x dof free control points [rad or m] (0 x dof: the quintic)
};

//! Clamped quintic (degree 5) B-spline per joint on a uniform clamped knot vector over [0, T].
//! Control points: q0 three times, the k free interior points, qf three times. The repeated end
//! points pin the end positions and make the velocity and the acceleration zero at both ends for any
//! interior points; with k = 0 the curve is exactly the quintic point-to-point move. Derivatives up
//! to jerk are analytic: whenever the control points change, each knot span's polynomial is stored as
//! its Taylor coefficients at the span start (from Piegl & Tiller's basis-function derivatives, The
//! NURBS Book A2.3), so sample() is one Horner evaluation.
class BSplineTrajectory final : public Trajectory {
 public:
  static constexpr int kDegree = 5;

  //! q0, qf: end positions [rad or m]; duration > 0 [s]; interior: k x dof free control points
  //! [rad or m], k >= 0 (a 0 x dof matrix gives the quintic move).
  BSplineTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                    const Eigen::Ref<const Eigen::VectorXd>& qf, double duration,
                    const Eigen::Ref<const Eigen::MatrixXd>& interior);

  //! The count x dof interior control points that make the spline coincide with the quintic move
  //! from q0 to qf (up to rounding): the quintic's polar form (blossom) at consecutive knots.
  static Eigen::MatrixXd quintic_interior(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                          const Eigen::Ref<const Eigen::VectorXd>& qf, int count);

  //! Replaces the interior control points (same k x dof shape) without allocating.
  void set_interior(const Eigen::Ref<const Eigen::MatrixXd>& interior);
  //! The current k x dof interior control points [rad or m].
  Eigen::MatrixXd interior() const;
  //! Free interior control points k [-].
  int interior_count() const { return static_cast<int>(control_.cols()) - 6; }

  ReferenceSpec spec() const override;
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;

 private:
  void update_taylor();  // recomputes taylor_ from control_, allocation-free

  Eigen::MatrixXd control_;  // dof x (k + 6): one control point per column
  Eigen::VectorXd knots_;    // k + 12 knots on the normalized interval [0, 1]
  Eigen::MatrixXd taylor_;   // dof x 6 (k + 1): span s, power m in column 6 s + m (normalized time)
};

//! The reference of a spec (make_reference of reference_spec.hpp dispatches here).
std::unique_ptr<Trajectory> make_reference(const BSplineSpec& spec);

}  // namespace psofnn
