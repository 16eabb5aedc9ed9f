#pragma once
//! Frames between Eigen and KDL, for the chain the model builds and the solvers that use it.
#include <kdl/frames.hpp>

#include <Eigen/Geometry>

namespace psofnn {

//! The KDL frame of a rotation and a translation [m].
inline KDL::Frame to_kdl(const Eigen::Matrix3d& r, const Eigen::Vector3d& p) {
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

//! The KDL frame of a rigid transform.
inline KDL::Frame to_kdl(const Eigen::Isometry3d& t) { return to_kdl(t.linear(), t.translation()); }

//! The rigid transform of a KDL frame.
inline Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
    t.translation()(r) = f.p(r);
  }
  return t;
}

}  // namespace psofnn
