#include "papertrack/estimation/absolute_orientation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace papertrack::estimation {

std::optional<geometry::Pose3> fit_rigid_transform(std::span<const Eigen::Vector3d> from,
                                                   std::span<const Eigen::Vector3d> to) {
  if (from.size() != to.size() || from.size() < 3) return std::nullopt;
  const double n = static_cast<double>(from.size());
  Eigen::Vector3d from_mean = Eigen::Vector3d::Zero(), to_mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    from_mean += from[i];
    to_mean += to[i];
  }
  from_mean /= n;
  to_mean /= n;
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero(), scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d a = from[i] - from_mean;
    cross.noalias() += (to[i] - to_mean) * a.transpose();
    scatter.noalias() += a * a.transpose();
  }
  if (!cross.allFinite() || !scatter.allFinite()) return std::nullopt;
  // Collinear `from`: the second largest principal spread vanishes next to the largest.
  const Eigen::Vector3d spread =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter, Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  if (!(spread(2) > 0) || !(spread(1) > 1e-6 * spread(2))) return std::nullopt;
  // to - to_mean = R (from - from_mean): R = U diag(1, 1, det(U V^T)) V^T of cross = U S V^T.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  geometry::Pose3 pose = geometry::Pose3::Identity();
  pose.linear() = svd.matrixU() * d * svd.matrixV().transpose();
  pose.translation() = to_mean - pose.linear() * from_mean;
  if (!pose.matrix().allFinite()) return std::nullopt;
  return pose;
}

}  // namespace papertrack::estimation
