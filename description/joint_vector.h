#pragma once
// Joint-space vectors and matrices with a small compile-time bound on their
// size: dynamic like Eigen::VectorXd, but stored inline, so the control-rate
// path (which never allocates) can use them freely.

#include <Eigen/Core>

namespace seabed {

inline constexpr int kMaxDof = 8;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;

}  // namespace seabed
