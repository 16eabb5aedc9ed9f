#include "psofnn/algorithm/kinematics.hpp"

#include <kdl/chainiksolverpos_lma.hpp>

#include <cmath>
#include <random>

#include "psofnn/model/kdl_frames.hpp"

namespace psofnn {

namespace {

double rotation_error(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// Brings revolute joint values into their limits by whole turns where that is possible.
bool fit_into_limits(const RobotModel& model, VectorJ& q) {
  for (int i = 0; i < model.dof(); ++i) {
    const JointLimits& lim = model.links()[i].limits;
    if (model.joints()[i].type == JointType::Revolute) {
      while (q(i) > lim.q_max && q(i) - 2.0 * M_PI >= lim.q_min) q(i) -= 2.0 * M_PI;
      while (q(i) < lim.q_min && q(i) + 2.0 * M_PI <= lim.q_max) q(i) += 2.0 * M_PI;
    }
    if (lim.position_beyond(q(i))) return false;
  }
  return true;
}

}  // namespace

void IkOptions::validate() const {
  require(max_iterations >= 1, "IkOptions.max_iterations", "must be >= 1", max_iterations);
  require(max_attempts >= 1, "IkOptions.max_attempts", "must be >= 1", max_attempts);
  require(position_tolerance > 0.0, "IkOptions.position_tolerance", "must be positive", position_tolerance);
  require(orientation_tolerance > 0.0, "IkOptions.orientation_tolerance", "must be positive", orientation_tolerance);
}

Kinematics::Kinematics(const RobotModel& model)
    : model_(model),
      fk_(model.chain()),
      jac_(model.chain()),
      q_kdl_(model.dof()),
      jac_kdl_(model.dof()) {
  tool.setIdentity();
  link_positions.setZero(model.dof(), 3);
  jacobian.setZero(6, model.dof());
}

Kinematics::~Kinematics() = default;

void Kinematics::load(const Eigen::Ref<const VectorJ>& q) {
  if (q.size() != model_.dof()) {
    throw InvalidInputError("q: expected " + std::to_string(model_.dof()) + " values, got " + std::to_string(q.size()));
  }
  q_kdl_.data = q;
  links_current_ = false;
}

const Eigen::Isometry3d& Kinematics::tool_pose(const Eigen::Ref<const VectorJ>& q) {
  load(q);
  KDL::Frame f;
  fk_.JntToCart(q_kdl_, f);
  tool = to_eigen(f);
  return tool;
}

Eigen::Isometry3d Kinematics::link_pose(const Eigen::Ref<const VectorJ>& q, int i) {
  load(q);
  if (i < 0 || i > model_.dof()) {
    throw InvalidInputError("link index: must be in [0, " + std::to_string(model_.dof()) + "], got " + std::to_string(i));
  }
  KDL::Frame f;
  fk_.JntToCart(q_kdl_, f, i);
  return to_eigen(f);
}

const FrameOrigins& Kinematics::compute_link_positions(const Eigen::Ref<const VectorJ>& q) {
  // The metrics ask at every logged reference, which holds still for the whole hold phase.
  if (links_current_ && q.size() == links_q_.size() && (q.array() == links_q_.array()).all()) return link_positions;
  load(q);
  // Our own placements (shared with the dynamics) instead of KDL's segment poses: the loop logs
  // these positions every cycle.
  for (int i = 0; i < model_.dof(); ++i) model_.joints()[i].place(q(i), rotation_[i], origin_[i]);
  Eigen::Matrix3d last_rotation;
  Eigen::Vector3d last_origin;
  chain_placements(model_.dof(), rotation_.data(), origin_.data(), link_positions, last_rotation, last_origin);
  tool.linear() = last_rotation;
  tool.translation() = last_origin + last_rotation * model_.tool();
  links_q_ = q;
  links_current_ = true;
  return link_positions;
}

const Matrix6J& Kinematics::compute_jacobian(const Eigen::Ref<const VectorJ>& q) {
  load(q);
  jac_.JntToJac(q_kdl_, jac_kdl_);
  jacobian = jac_kdl_.data;
  return jacobian;
}

VectorJ Kinematics::inverse(const Eigen::Isometry3d& target, const Eigen::Ref<const VectorJ>& q_init,
                            const IkOptions& options) {
  options.validate();
  load(q_init);
  require_finite(q_init, "q_init");
  require_finite(target.matrix(), "pose");
  Eigen::Matrix<double, 6, 1> weights;
  const double w_rot = options.position_only ? 0.0 : 1.0;
  weights << 1.0, 1.0, 1.0, w_rot, w_rot, w_rot;
  KDL::ChainIkSolverPos_LMA solver(model_.chain(), weights, 1e-12, options.max_iterations, 1e-15);
  const KDL::Frame goal = to_kdl(target);
  const int n = model_.dof();
  std::mt19937_64 rng(options.seed);
  KDL::JntArray seed(n), result(n);
  seed.data = q_init;
  double best_position = INFINITY;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    if (options.before_attempt) options.before_attempt(attempt);
    if (attempt > 0) {
      for (int i = 0; i < n; ++i) {
        const JointLimits& lim = model_.links()[i].limits;
        const double lo = std::isfinite(lim.q_min) ? lim.q_min : -M_PI;
        const double hi = std::isfinite(lim.q_max) ? lim.q_max : M_PI;
        seed(i) = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
    solver.CartToJnt(seed, goal, result);
    VectorJ q = result.data;
    if (!q.allFinite()) continue;
    const Eigen::Isometry3d reached = tool_pose(q);
    const double position_error = (reached.translation() - target.translation()).norm();
    best_position = std::min(best_position, position_error);
    const bool pose_ok = position_error <= options.position_tolerance &&
                         (options.position_only ||
                          rotation_error(reached.linear(), target.linear()) <= options.orientation_tolerance);
    if (pose_ok && fit_into_limits(model_, q)) return q;
  }
  throw FailureError("ik: no solution within the joint limits after " + std::to_string(options.max_attempts) +
                     " attempts (closest tool position error " + format_value(best_position) + " m); the pose may be unreachable");
}

Eigen::Isometry3d to_isometry(const Eigen::Matrix4d& matrix, const std::string& where) {
  require_finite(matrix, where);
  const Eigen::Matrix3d r = matrix.topLeftCorner<3, 3>();
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > 1e-6 || r.determinant() < 0.0) {
    throw InvalidInputError(where + ": the rotation block is not a proper rotation (orthogonality error " +
                            format_value(orthogonality) + ")");
  }
  if (!matrix.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12)) {
    throw InvalidInputError(where + ": the last row must be (0, 0, 0, 1)");
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = matrix.topRightCorner<3, 1>();
  return t;
}

}  // namespace psofnn
