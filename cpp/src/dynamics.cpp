#include "psofnn/dynamics.hpp"

#include <cmath>

namespace psofnn {

Dynamics::Dynamics(const RobotModel& model) : n_(model.dof()), gravity_vector_(model.gravity()) {
  for (int i = 0; i < n_; ++i) {
    const JointGeometry& g = model.joints()[i];
    const LinkInertia& in = model.links()[i].inertia;
    Body& b = bodies_[i];
    b.type = g.type;
    b.pre_rotation = g.pre_rotation;
    b.pre_translation = g.pre_translation;
    b.post_rotation = g.post_rotation;
    b.post_translation = g.post_translation;
    b.offset = g.offset;
    b.pre_identity = g.pre_rotation.isIdentity(0.0) && g.pre_translation.isZero(0.0);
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
  zero_.setZero(n_);
  cholesky.compute(MatrixJ::Identity(n_, n_));
}

void Dynamics::check(const Eigen::Ref<const VectorJ>& v, const char* what) const {
  if (v.size() != n_) {
    throw InvalidInputError(std::string(what) + ": expected " + std::to_string(n_) + " values, got " +
                            std::to_string(v.size()));
  }
}

void Dynamics::compute_placements(const Eigen::Ref<const VectorJ>& q) {
  // Callers often query several quantities at one q (the plant asks for M and C qd + g).
  if (placed_ && (q.array() == placed_q_.array()).all()) return;
  placed_q_ = q;
  placed_ = true;
  for (int i = 0; i < n_; ++i) {
    const Body& b = bodies_[i];
    if (b.type == JointType::Revolute) {
      const double angle = q(i) + b.offset;
      const double c = std::cos(angle), s = std::sin(angle);
      // Rz(angle) * post, row by row: the z row is unchanged.
      const Eigen::Matrix3d& P = b.post_rotation;
      const Eigen::Vector3d& t = b.post_translation;
      Eigen::Matrix3d rz_post;
      rz_post.row(0) = c * P.row(0) - s * P.row(1);
      rz_post.row(1) = s * P.row(0) + c * P.row(1);
      rz_post.row(2) = P.row(2);
      const Eigen::Vector3d rz_t(c * t.x() - s * t.y(), s * t.x() + c * t.y(), t.z());
      if (b.pre_identity) {
        rot_[i] = rz_post;
        pos_[i] = rz_t;
      } else {
        rot_[i].noalias() = b.pre_rotation * rz_post;
        pos_[i].noalias() = b.pre_rotation * rz_t;
        pos_[i] += b.pre_translation;
      }
    } else {
      rot_[i].noalias() = b.pre_rotation * b.post_rotation;
      pos_[i].noalias() = b.pre_rotation * (b.post_translation + Eigen::Vector3d(0.0, 0.0, q(i)));
      pos_[i] += b.pre_translation;
    }
  }
}

void Dynamics::rnea(const Eigen::Ref<const VectorJ>& qd, const Eigen::Ref<const VectorJ>& qdd_in, bool with_velocity,
                    const Eigen::Vector3d& base_linear_acceleration, VectorJ& out) {
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Vector3d dw = Eigen::Vector3d::Zero(), dv = base_linear_acceleration;
  for (int i = 0; i < n_; ++i) {
    const Body& b = bodies_[i];
    const Eigen::Matrix3d& R = rot_[i];
    const Eigen::Vector3d& p = pos_[i];
    // Spatial motion transform parent -> body, in (angular, linear-at-origin) form.
    Eigen::Vector3d dw_new = R.transpose() * dw + b.axis * qdd_in(i);
    Eigen::Vector3d dv_new = R.transpose() * (dv + dw.cross(p)) + b.axis_lin * qdd_in(i);
    if (with_velocity) {
      const Eigen::Vector3d w_new = R.transpose() * w + b.axis * qd(i);
      const Eigen::Vector3d v_new = R.transpose() * (v + w.cross(p)) + b.axis_lin * qd(i);
      // Velocity-product term v x (S qd).
      const Eigen::Vector3d sw = b.axis * qd(i), sv = b.axis_lin * qd(i);
      dw_new += w_new.cross(sw);
      dv_new += w_new.cross(sv) + v_new.cross(sw);
      w = w_new;
      v = v_new;
    }
    dw = dw_new;
    dv = dv_new;
    // Body force f = I a + v x* I v, with I about the body origin.
    const Eigen::Vector3d mc = b.mass * b.com;
    Eigen::Vector3d n = b.inertia_origin * dw + mc.cross(dv);
    Eigen::Vector3d f = b.mass * dv - mc.cross(dw);
    if (with_velocity) {
      const Eigen::Vector3d h_ang = b.inertia_origin * w + mc.cross(v);
      const Eigen::Vector3d h_lin = b.mass * v - mc.cross(w);
      n += w.cross(h_ang) + v.cross(h_lin);
      f += w.cross(h_lin);
    }
    n_torque_[i] = n;
    f_[i] = f;
  }
  for (int i = n_ - 1; i >= 0; --i) {
    const Body& b = bodies_[i];
    out(i) = b.axis.dot(n_torque_[i]) + b.axis_lin.dot(f_[i]);
    if (i > 0) {
      const Eigen::Vector3d rf = rot_[i] * f_[i];
      n_torque_[i - 1] += rot_[i] * n_torque_[i] + pos_[i].cross(rf);
      f_[i - 1] += rf;
    }
  }
}

const VectorJ& Dynamics::inverse_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                          const Eigen::Ref<const VectorJ>& qdd_in) {
  check(q, "q");
  check(qd, "qd");
  check(qdd_in, "qdd");
  compute_placements(q);
  rnea(qd, qdd_in, true, -gravity_vector_, tau);
  return tau;
}

const VectorJ& Dynamics::gravity_torques(const Eigen::Ref<const VectorJ>& q) {
  check(q, "q");
  compute_placements(q);
  rnea(zero_, zero_, false, -gravity_vector_, gravity);
  return gravity;
}

const VectorJ& Dynamics::nonlinear_effects(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd) {
  check(q, "q");
  check(qd, "qd");
  compute_placements(q);
  rnea(qd, zero_, true, -gravity_vector_, nonlinear);
  return nonlinear;
}

const MatrixJ& Dynamics::mass_matrix(const Eigen::Ref<const VectorJ>& q) {
  check(q, "q");
  compute_placements(q);
  // Composite rigid bodies in 3-vector form: mass, first moment h = m c, inertia about the origin.
  for (int i = n_ - 1; i >= 0; --i) {
    const Body& b = bodies_[i];
    comp_mass_[i] = b.mass;
    comp_moment_[i] = b.mass * b.com;
    comp_inertia_[i] = b.inertia_origin;
    if (i + 1 < n_) {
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
  for (int i = 0; i < n_; ++i) {
    const Body& b = bodies_[i];
    const Eigen::Vector3d& h = comp_moment_[i];
    Eigen::Vector3d n = comp_inertia_[i] * b.axis + h.cross(b.axis_lin);
    Eigen::Vector3d f = comp_mass_[i] * b.axis_lin - h.cross(b.axis);
    mass(i, i) = b.axis.dot(n) + b.axis_lin.dot(f);
    for (int j = i - 1; j >= 0; --j) {
      const Eigen::Vector3d rf = rot_[j + 1] * f;
      n = rot_[j + 1] * n + pos_[j + 1].cross(rf);
      f = rf;
      const double value = bodies_[j].axis.dot(n) + bodies_[j].axis_lin.dot(f);
      mass(i, j) = value;
      mass(j, i) = value;
    }
  }
  return mass;
}

void Dynamics::factorize(const Eigen::Ref<const VectorJ>& q) {
  mass_matrix(q);
  cholesky.compute(mass);
}

const VectorJ& Dynamics::forward_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                          const Eigen::Ref<const VectorJ>& tau_in) {
  check(tau_in, "tau");
  nonlinear_effects(q, qd);
  mass_matrix(q);
  cholesky.compute(mass);
  qdd = tau_in - nonlinear;
  cholesky.solveInPlace(qdd);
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
