// The residuals osprey ships (paper (11)-(12) and what pick-and-place needs). All weights are
// given as weights w >= 0 of 1/2 w e^2, i.e. the residual is sqrt(w) e.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "osprey/ocp/residual_base.hpp"

namespace osprey::ocp {

/// State tracking through the lift operator: r = sqrt(w) .* (x (-) x_target) (paper (11)-(12),
/// (13)); Rx = diag(sqrt w) difference_jacobian (dcay^-1(-Delta) on the pose, paper (17)).
/// Zero weights on pose and joint entries give the paper's velocity-only stage cost Q_k.
std::shared_ptr<const Residual> make_state_residual(const DynamicsModel& model, Eigen::VectorXd target,
                                                    Eigen::VectorXd weights);
/// Control tracking: r = sqrt(w) .* (u - u_target).
std::shared_ptr<const Residual> make_control_residual(const DynamicsModel& model, Eigen::VectorXd target,
                                                      Eigen::VectorXd weights);
/// A frame's world position at a target (the gripper tip at the object): r = sqrt(w) .* (p - target).
std::shared_ptr<const Residual> make_frame_position_residual(const DynamicsModel& model, int frame,
                                                             Eigen::Vector3d target, Eigen::Vector3d weights);
/// Soft joint limits (floating-base models): r_i = sqrt(w) (max(0, lower_i + margin - r_i) +
/// max(0, r_i - upper_i + margin)).
std::shared_ptr<const Residual> make_joint_limit_residual(const DynamicsModel& model, Eigen::VectorXd lower,
                                                          Eigen::VectorXd upper, double margin, double weight);
/// Soft ground clearance of frames: r_j = sqrt(w) max(0, height - z(frame_j)).
std::shared_ptr<const Residual> make_ground_clearance_residual(const DynamicsModel& model, std::vector<int> frames,
                                                               double height, double weight);
/// Soft tilt limit of the base: r = sqrt(w) max(0, cos(max_tilt) - (R e_z) . e_z).
std::shared_ptr<const Residual> make_tilt_residual(const DynamicsModel& model, double max_tilt_rad, double weight);

}  // namespace osprey::ocp
