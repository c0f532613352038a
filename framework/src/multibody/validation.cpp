#include "validation.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

namespace osprey::multibody::detail {

std::string inertia_problem(const InertiaDescription& inertia) {
  std::ostringstream out;
  const Eigen::Matrix3d& J = inertia.rotational;
  if (!std::isfinite(inertia.mass) || inertia.mass < 0.0) {
    out << "mass must be finite and >= 0, got " << inertia.mass;
    return out.str();
  }
  if (!J.allFinite() || !inertia.com.allFinite()) return "inertia and centre of mass must be finite";
  const double scale = std::max(J.cwiseAbs().maxCoeff(), 1e-300);
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return "rotational inertia must be symmetric";
  }
  if (inertia.mass == 0.0) {
    if (J.cwiseAbs().maxCoeff() != 0.0) return "a massless link must have zero rotational inertia";
    return {};
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  if (!(l[0] > 0.0)) {
    out << "rotational inertia must be symmetric positive definite, its eigenvalues are (" << l[0] << ", " << l[1]
        << ", " << l[2] << ")";
    return out.str();
  }
  if (l[0] + l[1] < l[2] * (1.0 - 1e-9)) {
    out << "rotational inertia violates the triangle inequality of a rigid body: principal moments (" << l[0] << ", "
        << l[1] << ", " << l[2] << ") need J1 + J2 >= J3";
    return out.str();
  }
  return {};
}

std::string rotation_problem(const Eigen::Matrix3d& R) {
  if (!R.allFinite()) return "rotation must be finite";
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      std::abs(R.determinant() - 1.0) > 1e-6) {
    return "rotation must be orthonormal with determinant +1";
  }
  return {};
}

}  // namespace osprey::multibody::detail
