// The best rigid motion between two point sets (least squares; Kabsch 1976, Arun, Huang and
// Blostein 1987), as the moving forces of thesis §4.2.1 need it.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/mesh.h"

namespace fabkit {

//! R and t with R·src_k + t ≈ dst_k in the least-squares sense (R a rotation, det +1). Points
//! (nearly) on a line, or fewer than three, leave the rotation about that line undetermined: R is
//! then the identity and t the shift of the centroids. src and dst have the same size (≥ 1).
void rigid_fit(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, Eigen::Matrix3d& rot, Vec3& trans);

}  // namespace fabkit
