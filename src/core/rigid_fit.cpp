#include "core/rigid_fit.h"

#include <Eigen/SVD>

namespace fabkit {

void rigid_fit(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, Eigen::Matrix3d& rot, Vec3& trans) {
  Vec3 cs = Vec3::Zero(), cd = Vec3::Zero();
  for (std::size_t k = 0; k < src.size(); ++k) {
    cs += src[k];
    cd += dst[k];
  }
  cs /= static_cast<double>(src.size());
  cd /= static_cast<double>(src.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < src.size(); ++k) h += (src[k] - cs) * (dst[k] - cd).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (!(svd.singularValues()[1] > 1e-9 * svd.singularValues()[0])) {
    // Points (nearly) on a line or fewer than three: the rotation about that line is undetermined;
    // keep the translation only.
    rot.setIdentity();
    trans = cd - cs;
    return;
  }
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  rot = svd.matrixV() * d * svd.matrixU().transpose();
  trans = cd - rot * cs;
}

}  // namespace fabkit
