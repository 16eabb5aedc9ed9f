#include "psofnn/algorithm/dynamics.hpp"

#include <cmath>
#include <type_traits>

namespace psofnn {

Dynamics::Dynamics(const RobotModel& model)
    : n_(model.dof()), gravity_vector_(model.gravity()), tool_(model.tool()) {
  for (int i = 0; i < n_; ++i) {
    const JointGeometry& g = model.joints()[i];
    const LinkInertia& in = model.links()[i].inertia;
    Body& b = bodies_[i];
    b.geometry = g;
    // The joint's z axis through the joint frame's origin, seen from the body (post) frame.
    b.axis = g.post_rotation.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d joint_origin = -g.post_rotation.transpose() * g.post_translation;
    b.axis_lin = g.type == JointType::Revolute ? joint_origin.cross(b.axis) : b.axis;
    if (g.type == JointType::Prismatic) b.axis = Eigen::Vector3d::Zero();
    b.mass = in.mass;
    b.com = in.com;
    b.inertia_origin = in.inertia + in.mass * (in.com.squaredNorm() * Eigen::Matrix3d::Identity() - in.com * in.com.transpose());
  }
  tau.setZero(n_);
  mass.setZero(n_, n_);
  gravity.setZero(n_);
  nonlinear.setZero(n_);
  qdd.setZero(n_);
  factor_.setZero(n_, n_);
  origins.setZero(n_, 3);
  tool_position.setZero();
}

void Dynamics::check(const Eigen::Ref<const VectorJ>& v, const char* what) const {
  if (v.size() != n_) {
    throw InvalidInputError(std::string(what) + ": expected " + std::to_string(n_) + " values, got " +
                            std::to_string(v.size()));
  }
}

void Dynamics::compute_placements(const Eigen::Ref<const VectorJ>& q) {
  // Callers often query several quantities at one q (the loop logs the frames the plant then uses).
  if (placed_ && (q.array() == placed_q_.array()).all()) return;
  placed_q_ = q;
  placed_ = true;
  gravity_current_ = false;
  for (int i = 0; i < n_; ++i) bodies_[i].geometry.place(q(i), rot_[i], pos_[i]);
}

const FrameOrigins& Dynamics::frame_origins(const Eigen::Ref<const VectorJ>& q) {
  check(q, "q");
  compute_placements(q);
  Eigen::Matrix3d last_rotation;
  Eigen::Vector3d last_origin;
  chain_placements(n_, rot_.data(), pos_.data(), origins, last_rotation, last_origin);
  tool_position = last_origin + last_rotation * tool_;
  return origins;
}

namespace {

// Calls f with the chain length as a compile-time constant for the common sizes (the fused
// pass's loops then unroll), or 0 meaning "use the run-time size".
template <class F>
void with_size(int n, F&& f) {
  switch (n) {
    case 3: f(std::integral_constant<int, 3>()); break;
    case 6: f(std::integral_constant<int, 6>()); break;
    case 7: f(std::integral_constant<int, 7>()); break;
    default: f(std::integral_constant<int, 0>()); break;
  }
}

}  // namespace

// The kernels are built from many tiny Eigen 3-vector expressions that GCC's inliner stops
// inlining part-way in the fused forward pass; inlining all of it there makes it about twice as
// fast. A kernel called alone (RNEA, CRBA) is faster left to the inliner at the run-time size.
#if defined(__GNUC__)
#define PSOFNN_FLATTEN __attribute__((flatten))
#else
#define PSOFNN_FLATTEN
#endif

template <int N, bool Velocity, bool Acceleration>
void Dynamics::rnea(const double* qd, const double* qdd_in, const Eigen::Vector3d& base_linear_acceleration,
                    double* out) {
  const int n = N > 0 ? N : n_;
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Vector3d dw = Eigen::Vector3d::Zero(), dv = base_linear_acceleration;
  for (int i = 0; i < n; ++i) {
    const Body& b = bodies_[i];
    const Eigen::Matrix3d& R = rot_[i];
    const Eigen::Vector3d& p = pos_[i];
    // Spatial motion transform parent -> body, in (angular, linear-at-origin) form.
    Eigen::Vector3d dw_new = R.transpose() * dw;
    Eigen::Vector3d dv_new = R.transpose() * (dv + dw.cross(p));
    if (Acceleration) {
      dw_new += b.axis * qdd_in[i];
      dv_new += b.axis_lin * qdd_in[i];
    }
    if (Velocity) {
      const Eigen::Vector3d w_new = R.transpose() * w + b.axis * qd[i];
      const Eigen::Vector3d v_new = R.transpose() * (v + w.cross(p)) + b.axis_lin * qd[i];
      // Velocity-product term v x (S qd).
      const Eigen::Vector3d sw = b.axis * qd[i], sv = b.axis_lin * qd[i];
      dw_new += w_new.cross(sw);
      dv_new += w_new.cross(sv) + v_new.cross(sw);
      w = w_new;
      v = v_new;
    }
    dw = dw_new;
    dv = dv_new;
    // Body force f = I a + v x* I v, with I about the body origin.
    const Eigen::Vector3d mc = b.mass * b.com;
    Eigen::Vector3d nt = b.inertia_origin * dw + mc.cross(dv);
    Eigen::Vector3d f = b.mass * dv - mc.cross(dw);
    if (Velocity) {
      const Eigen::Vector3d h_ang = b.inertia_origin * w + mc.cross(v);
      const Eigen::Vector3d h_lin = b.mass * v - mc.cross(w);
      nt += w.cross(h_ang) + v.cross(h_lin);
      f += w.cross(h_lin);
    }
    n_torque_[i] = nt;
    f_[i] = f;
  }
  for (int i = n - 1; i >= 0; --i) {
    const Body& b = bodies_[i];
    out[i] = b.axis.dot(n_torque_[i]) + b.axis_lin.dot(f_[i]);
    if (i > 0) {
      const Eigen::Vector3d rf = rot_[i] * f_[i];
      n_torque_[i - 1] += rot_[i] * n_torque_[i] + pos_[i].cross(rf);
      f_[i - 1] += rf;
    }
  }
}

template <int N>
void Dynamics::crba() {
  const int n = N > 0 ? N : n_;
  // Composite rigid bodies in 3-vector form: mass, first moment h = m c, inertia about the origin.
  for (int i = n - 1; i >= 0; --i) {
    const Body& b = bodies_[i];
    comp_mass_[i] = b.mass;
    comp_moment_[i] = b.mass * b.com;
    comp_inertia_[i] = b.inertia_origin;
    if (i + 1 < n) {
      const Eigen::Matrix3d& R = rot_[i + 1];
      const Eigen::Vector3d& p = pos_[i + 1];
      const double m = comp_mass_[i + 1];
      const Eigen::Vector3d h = R * comp_moment_[i + 1];
      comp_mass_[i] += m;
      comp_moment_[i] += h + m * p;
      // Inertia about the parent origin: R I R' - m [p]^2 - [p][h] - [h][p], expanded.
      const Eigen::Matrix3d mp_h = (m * p + h) * p.transpose();
      const Eigen::Matrix3d rotated = R * comp_inertia_[i + 1];
      Eigen::Matrix3d moved = rotated * R.transpose();
      moved -= mp_h + mp_h.transpose();
      moved += m * p * p.transpose();
      moved.diagonal().array() += m * p.squaredNorm() + 2.0 * p.dot(h);
      comp_inertia_[i] += moved;
    }
  }
  for (int i = 0; i < n; ++i) {
    const Body& b = bodies_[i];
    const Eigen::Vector3d& h = comp_moment_[i];
    Eigen::Vector3d nt = comp_inertia_[i] * b.axis + h.cross(b.axis_lin);
    Eigen::Vector3d f = comp_mass_[i] * b.axis_lin - h.cross(b.axis);
    mass(i, i) = b.axis.dot(nt) + b.axis_lin.dot(f);
    for (int j = i - 1; j >= 0; --j) {
      const Eigen::Vector3d rf = rot_[j + 1] * f;
      nt = rot_[j + 1] * nt + pos_[j + 1].cross(rf);
      f = rf;
      const double value = bodies_[j].axis.dot(nt) + bodies_[j].axis_lin.dot(f);
      mass(i, j) = value;
      mass(j, i) = value;
    }
  }
}

// (M + diag(armature)) x = b by LDL^T of the lower triangle, into factor_; x overwrites b.
template <int N>
void Dynamics::solve(const double* armature, double* x) {
  const int n = N > 0 ? N : n_;
  double* L = factor_.data();  // column-major, leading dimension n
  const double* M = mass.data();
  for (int j = 0; j < n; ++j) {
    double d = M[j + j * n] + (armature ? armature[j] : 0.0);
    for (int k = 0; k < j; ++k) d -= L[j + k * n] * L[j + k * n] * diag_[k];
    diag_[j] = d;
    for (int i = j + 1; i < n; ++i) {
      double s = M[i + j * n];
      for (int k = 0; k < j; ++k) s -= L[i + k * n] * L[j + k * n] * diag_[k];
      L[i + j * n] = s / d;
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < i; ++k) x[i] -= L[i + k * n] * x[k];
  }
  for (int i = n - 1; i >= 0; --i) {
    x[i] /= diag_[i];
    for (int k = i + 1; k < n; ++k) x[i] -= L[k + i * n] * x[k];
  }
}

template <int N>
PSOFNN_FLATTEN void Dynamics::forward(const double* qd, const double* tau_in, const double* armature) {
  rnea<N, true, false>(qd, nullptr, -gravity_vector_, nonlinear.data());
  crba<N>();
  const int n = N > 0 ? N : n_;
  for (int i = 0; i < n; ++i) qdd[i] = tau_in[i] - nonlinear[i];
  solve<N>(armature, qdd.data());
}

const VectorJ& Dynamics::inverse_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                          const Eigen::Ref<const VectorJ>& qdd_in) {
  check(q, "q");
  check(qd, "qd");
  check(qdd_in, "qdd");
  compute_placements(q);
  rnea<0, true, true>(qd.data(), qdd_in.data(), -gravity_vector_, tau.data());
  return tau;
}

const VectorJ& Dynamics::gravity_torques(const Eigen::Ref<const VectorJ>& q) {
  check(q, "q");
  compute_placements(q);
  // Controllers ask for g at the reference, which holds still for the whole hold phase.
  if (gravity_current_) return gravity;
  rnea<0, false, false>(nullptr, nullptr, -gravity_vector_, gravity.data());
  gravity_current_ = true;
  return gravity;
}

const VectorJ& Dynamics::nonlinear_effects(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd) {
  check(q, "q");
  check(qd, "qd");
  compute_placements(q);
  rnea<0, true, false>(qd.data(), nullptr, -gravity_vector_, nonlinear.data());
  return nonlinear;
}

const MatrixJ& Dynamics::mass_matrix(const Eigen::Ref<const VectorJ>& q) {
  check(q, "q");
  compute_placements(q);
  crba<0>();
  return mass;
}

const VectorJ& Dynamics::forward_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                          const Eigen::Ref<const VectorJ>& tau_in) {
  return checked_forward(q, qd, tau_in, nullptr);
}

const VectorJ& Dynamics::forward_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                          const Eigen::Ref<const VectorJ>& tau_in,
                                          const Eigen::Ref<const VectorJ>& armature) {
  check(armature, "armature");
  return checked_forward(q, qd, tau_in, armature.data());
}

const VectorJ& Dynamics::checked_forward(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                         const Eigen::Ref<const VectorJ>& tau_in, const double* armature) {
  check(q, "q");
  check(qd, "qd");
  check(tau_in, "tau");
  compute_placements(q);
  with_size(n_, [&](auto N) { forward<N()>(qd.data(), tau_in.data(), armature); });
  return qdd;
}

double Dynamics::kinetic_energy(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd) {
  check(qd, "qd");
  mass_matrix(q);
  return 0.5 * qd.dot(mass * qd);
}

double Dynamics::potential_energy(const Eigen::Ref<const VectorJ>& q) {
  check(q, "q");
  compute_placements(q);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double energy = 0.0;
  for (int i = 0; i < n_; ++i) {
    p += R * pos_[i];
    R = R * rot_[i];
    energy -= bodies_[i].mass * gravity_vector_.dot(p + R * bodies_[i].com);
  }
  return energy;
}

}  // namespace psofnn
