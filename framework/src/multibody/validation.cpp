// Checks of robot descriptions and their inertias (validation.hpp).
#include "validation.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include <Eigen/Eigenvalues>

#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model_error.hpp"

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
  const Eigen::Vector3d& l = eig.eigenvalues();  // ascending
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

std::string where(const RobotDescription& d) {
  if (!d.source.empty()) return d.source + ": ";
  return "robot description '" + d.name + "': ";
}

void fail(const RobotDescription& d, const std::string& message) { throw ModelError(where(d) + message); }

namespace {

void validate_bodies(const RobotDescription& d) {
  if (d.bodies.empty()) fail(d, "expected at least one body (the floating base)");
  if (d.bodies[0].parent != -1) fail(d, "bodies[0] must be the floating base (parent -1)");
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    const BodyDescription& b = d.bodies[i];
    const std::string body = "body '" + b.name + "': ";
    if (const std::string p = inertia_problem(b.inertia); !p.empty()) fail(d, body + p);
    if (i == 0) continue;
    if (b.parent < 0 || b.parent >= static_cast<int>(i)) {
      fail(d, body + "parent index must refer to an earlier body (tree in topological order)");
    }
    if (const std::string p = rotation_problem(b.joint_origin.R); !p.empty()) {
      fail(d, body + "joint origin: " + p);
    }
    if (!b.joint_origin.p.allFinite()) fail(d, body + "joint origin position must be finite");
    if (!b.joint_axis.allFinite() || b.joint_axis.norm() < 1e-9) {
      fail(d, body + "joint '" + b.joint_name + "' needs a non-zero axis");
    }
    if (!(b.position_lower <= b.position_upper)) {
      fail(d, body + "joint '" + b.joint_name + "' needs lower limit <= upper limit");
    }
    if (!(b.effort_limit > 0.0) || !std::isfinite(b.effort_limit)) {
      fail(d, body + "joint '" + b.joint_name +
                  "' needs a finite positive torque/force limit (URDF <limit effort> or YAML "
                  "joint_torque_limits)");
    }
  }
}

void validate_rotors(const RobotDescription& d) {
  for (std::size_t i = 0; i < d.rotors.size(); ++i) {
    const RotorDescription& r = d.rotors[i];
    const std::string rotor = "rotor '" + r.name + "': ";
    if (!r.position.allFinite()) fail(d, rotor + "position must be finite");
    if (!r.axis.allFinite() || r.axis.norm() < 1e-9) fail(d, rotor + "axis must be non-zero");
    if (r.spin != 1 && r.spin != -1) fail(d, rotor + "spin must be +1 or -1");
    if (!(r.thrust_constant > 0.0) || !std::isfinite(r.thrust_constant)) {
      fail(d, rotor + "thrust_constant must be > 0");
    }
    if (!(r.moment_constant >= 0.0) || !std::isfinite(r.moment_constant)) {
      fail(d, rotor + "moment_constant must be >= 0");
    }
    if (!(r.min_speed >= 0.0 && r.min_speed < r.max_speed && std::isfinite(r.max_speed))) {
      fail(d, rotor + "speeds must satisfy 0 <= min_speed < max_speed < inf");
    }
  }
  if (!(d.thrust_curve_factor >= 0.0 && d.thrust_curve_factor <= 1.0))
    fail(d, "thrust_curve.thr_mdl_fac (PX4's THR_MDL_FAC) must be in [0, 1], got " +
                std::to_string(d.thrust_curve_factor));
}

/// Checks the frames (valid bodies, unique names) and returns the tip frame's index.
int validate_frames(const RobotDescription& d) {
  std::vector<std::string> frame_names;
  for (const FrameDescription& f : d.frames) {
    if (f.body < 0 || f.body >= static_cast<int>(d.bodies.size())) {
      fail(d, "frame '" + f.name + "': body index out of range");
    }
    for (const std::string& other : frame_names) {
      if (other == f.name) fail(d, "frame name '" + f.name + "' is used twice");
    }
    frame_names.push_back(f.name);
  }
  int tip_frame = -1;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    if (d.frames[i].name == d.tip_frame) tip_frame = static_cast<int>(i);
  }
  if (tip_frame < 0) {
    std::string message = "tip link '" + d.tip_frame + "' is not a link of the model";
    if (const std::string near = nearest_name(d.tip_frame, frame_names); !near.empty()) {
      message += "; did you mean '" + near + "'?";
    }
    fail(d, message);
  }
  return tip_frame;
}

}  // namespace

int validate_description(const RobotDescription& d) {
  validate_bodies(d);
  double mass = 0.0;
  for (const BodyDescription& b : d.bodies) mass += b.inertia.mass;
  if (!(mass > 0.0)) fail(d, "the robot has zero total mass (every link's <inertial><mass> is 0 or missing)");
  validate_rotors(d);
  return validate_frames(d);
}

}  // namespace osprey::multibody::detail
