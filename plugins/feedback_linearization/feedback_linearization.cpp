// feedback_linearization: the paper's high-rate nonlinear tracking controller of the vehicle
// (§I, §IV-B): it tracks the NMPC reference's pose and velocity with a geometric controller on
// SE(3), linearizing the locked vehicle + arm through its 6 x 6 spatial inertia, with the NMPC's
// rotor wrench as feed-forward, and allocates thrust and torques to rotor speeds squared.
//
// Control law (all vectors of the base link origin; R the base attitude, M the total mass):
//   W_ff = (tau_ff, f_ff) = B_r u_ref          reference rotor inputs (coupled vehicle + arm), or
//        = (M(r) vdot_ref + b(q, v))_base      inverse dynamics of the reference, when it has no controls
//   a_fb  = -Kp e_p - Kd e_v - Ki int e_p      world frame, e = actual - reference
//   F_d   = R_ref f_ff + M a_fb                desired force (world), tilt limited
//   R_d   = [b1 b2 b3], b3 = F_d / |F_d|, heading b1 from the reference's x axis
//   alpha = -K_R e_R - K_w e_w,  e_R = vee(R_d^T R - R^T R_d) / 2,  e_w = w - R^T R_d R_d^T R_ref w_ref
//   tau   = tau_ff + M6_ww(r) alpha + M6_wv(r) R^T a_fb      (M6: top-left 6 x 6 of M(r), paper (4))
//   T     = F_d . R e_z + e_z . M6_vw(r) alpha
// The M6 terms are the feedback linearization of the locked system: the torque that makes the
// linear correction act at the base origin without rotating the vehicle when the centre of mass
// (arm) is offset, and the rotational inertia of vehicle + arm at the current joint angles.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "attitude_setpoint.hpp"
#include "inertial_descent.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/multibody/thrust_curve.hpp"
#include "osprey/plugin.hpp"
#include "osprey/reference_sampler.hpp"
#include "osprey/state_view.hpp"
#include "rotor_allocation.hpp"

namespace osprey::feedback_linearization {
namespace {

namespace mb = osprey::multibody;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

Vector3d vector3(const std::vector<double>& v) { return Vector3d(v[0], v[1], v[2]); }

class FeedbackLinearization final : public osprey::Controller {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "feedback_linearization";
    d.version = "1.0.0";
    d.description =
        "Geometric SE(3) tracking of a reference trajectory, feedback-linearized through the vehicle + arm's locked "
        "inertia, with the reference's rotor wrench as feed-forward; prioritized allocation to rotor speeds squared";
    d.default_rate_hz = 250.0;
    d.params = {
        ParamSpec::path("model").describe("model YAML (URDF + rotors): mass, inertia, centre of mass, rotor geometry"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("gravity magnitude along -z [m/s^2]"),
        ParamSpec::reals("kp_position", std::vector<double>{6.25, 6.25, 9.0})
            .length(3)
            .range(0, 1e4)
            .describe("position gains (world x, y, z) [1/s^2]"),
        ParamSpec::reals("kd_velocity", std::vector<double>{5.0, 5.0, 6.0})
            .length(3)
            .range(0, 1e4)
            .describe("velocity gains (world x, y, z) [1/s]"),
        ParamSpec::reals("ki_position", std::vector<double>{0.0, 0.0, 0.0})
            .length(3)
            .range(0, 1e4)
            .describe("integral gains on the position error (world x, y, z) [1/s^3]"),
        ParamSpec::reals("integral_limit", std::vector<double>{2.0, 2.0, 2.0})
            .length(3)
            .range(0, 100)
            .describe("bound of each integral term [m/s^2]"),
        ParamSpec::reals("ki_attitude", std::vector<double>{0.0, 0.0, 0.0})
            .length(3)
            .range(0, 1e6)
            .describe("integral gains on the attitude error (body x, y, z) [1/s^3]: a centre-of-mass offset or a "
                      "steady torque the model lacks"),
        ParamSpec::real("attitude_integral_limit", 6.0)
            .range(0, 1e4)
            .describe("bound of each attitude integral term [rad/s^2]"),
        ParamSpec::reals("kp_attitude", std::vector<double>{150.0, 150.0, 40.0})
            .length(3)
            .range(0, 1e6)
            .describe("attitude gains (body x, y, z) [1/s^2]"),
        ParamSpec::reals("kd_rate", std::vector<double>{24.0, 24.0, 12.0})
            .length(3)
            .range(0, 1e5)
            .describe("angular rate gains (body x, y, z) [1/s]"),
        ParamSpec::real("max_tilt_rad", 0.7)
            .range(0.05, 1.5)
            .describe("largest tilt of the desired force from vertical [rad]"),
        ParamSpec::boolean("use_reference_controls", true)
            .describe(
                "feed-forward from the reference's rotor inputs; false: inverse dynamics of the reference states"),
        ParamSpec::real("state_timeout_s", 0.1)
            .range(1e-3, 10)
            .describe("a state older than this counts as invalid [s]"),
        ParamSpec::real("stale_hold_s", 0.5)
            .range(0, 10)
            .describe("on an invalid state, repeat the last command this long before the failsafe [s]"),
        ParamSpec::real("failsafe_thrust_ratio", 0.9)
            .range(0, 1.5)
            .describe("failsafe: level-hover wrench at the last joint angles scaled by this (< 1 descends; 0 = rotors "
                      "at minimum)"),
        ParamSpec::boolean("publish_attitude_setpoint", false)
            .describe("publish attitude_setpoint even when no input is connected to it (to record it); it is always "
                      "published when connected"),
    };
    d.reports = {
        {"references_received", "reference trajectories received"},
        {"references_rejected", "reference trajectories ignored as malformed"},
        {"saturated_steps", "steps whose rotor command saturated"},
        {"stale_steps", "steps without a fresh state estimate"},
        {"failsafe_steps", "steps in the failsafe (no usable reference or state)"},
    };
    describe_descent(d);
    return d;
  }

  /// The inertial descent's parameters and reports (inertial_descent.hpp).
  static void describe_descent(osprey::PluginDescriptor& d) {
    using osprey::ParamSpec;
    for (ParamSpec& spec : std::vector<ParamSpec>{
             ParamSpec::real("descent_speed", 0.5)
                 .range(0.05, 3)
                 .describe("inertial descent (state lost, `imu` alive): vertical speed [m/s]"),
             ParamSpec::real("descent_retreat_m", 0.5)
                 .range(0, 5)
                 .describe("inertial descent: back off this far against the heading before descending (the arm reaches "
                           "forward) [m]"),
             ParamSpec::real("imu_timeout_s", 0.05)
                 .range(1e-3, 1)
                 .describe("inertial descent: the IMU counts as stopped without a sample for this long [s]"),
             ParamSpec::real("touchdown_accel", 5.0)
                 .range(0.5, 100)
                 .describe("inertial descent: a specific force above gravity by this is the touchdown impact [m/s^2]"),
         })
      d.params.push_back(std::move(spec));
    d.reports.push_back({"descent_steps", "failsafe steps flown as the inertial descent (hold, descend, idle)"});
    d.reports.push_back({"touchdown_s", "time of the inertial descent's touchdown (rotors idle) [s], -1 if none"});
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    model_.emplace(mb::model_from_param(p, Vector3d(0, 0, -p.get_double("gravity"))));
    const mb::Model& m = *model_;
    n_ = m.num_joints();
    nr_ = m.num_rotors();
    nx_ = static_cast<int>(osprey::flat_state_size(n_));
    nv_ = m.num_velocities();
    nu_ = m.num_controls();
    mass_ = m.total_mass();
    gravity_ = p.get_double("gravity");
    rotor_block_ = m.control_matrix().topLeftCorner(6, nr_);
    try {
      allocation_.emplace(rotor_block_, m.control_lower_bound().head(nr_), m.control_upper_bound().head(nr_));
    } catch (const std::invalid_argument& e) {
      throw osprey::InputError(p.where("model"), std::string("parameter 'model': ") + e.what());
    }
    try {
      setpoint_.emplace(mb::ThrustCurve::collective(m), rotor_block_.row(5).transpose());
    } catch (const std::invalid_argument& e) {
      throw osprey::InputError(p.where("model"), std::string("parameter 'model': ") + e.what());
    }
    publish_setpoint_ = p.get_bool("publish_attitude_setpoint");
    kp_ = vector3(p.get_doubles("kp_position"));
    kd_ = vector3(p.get_doubles("kd_velocity"));
    ki_ = vector3(p.get_doubles("ki_position"));
    integral_limit_ = vector3(p.get_doubles("integral_limit"));
    kR_ = vector3(p.get_doubles("kp_attitude"));
    kiR_ = vector3(p.get_doubles("ki_attitude"));
    attitude_integral_limit_ = p.get_double("attitude_integral_limit");
    kw_ = vector3(p.get_doubles("kd_rate"));
    tan_max_tilt_ = std::tan(p.get_double("max_tilt_rad"));
    use_controls_ = p.get_bool("use_reference_controls");
    state_timeout_ = osprey::from_seconds(p.get_double("state_timeout_s"));
    stale_hold_ = osprey::from_seconds(p.get_double("stale_hold_s"));
    failsafe_ratio_ = p.get_double("failsafe_thrust_ratio");
    InertialDescentParameters descent;
    descent.gravity = gravity_;
    descent.descent_speed = p.get_double("descent_speed");
    descent.hold_s = p.get_double("stale_hold_s");
    descent.imu_timeout_s = p.get_double("imu_timeout_s");
    descent.touchdown_accel = p.get_double("touchdown_accel");
    descent.retreat = p.get_double("descent_retreat_m");
    descent_.emplace(descent);
    idle_u_ = m.control_lower_bound().head(nr_);

    data_.emplace(m.create_data());
    r_.setZero(n_);
    v_.setZero(nv_);
    r_ref_.setZero(n_);
    v_ref_.setZero(nv_);
    zero_v_.setZero(nv_);
    last_r_ = m.neutral_state().r;
    sample_.resize(nx_, nu_, nv_);
    u_.setZero(nr_);
    last_u_.setZero(nr_);
    failsafe_u_.setZero(nr_);
    osprey::msg::RotorCommand rotors;
    rotors.speeds_squared.setZero(nr_);
    rotors_pool_.emplace(rotors);
    osprey::msg::Vector wrench;
    wrench.data.assign(12, 0.0);
    wrench_pool_.emplace(wrench);
    setpoint_pool_.emplace(osprey::msg::VehicleAttitudeSetpoint{});
  }

  void DoActivate() override {
    const double rate = context().rate_hz();
    if (rate > 0 && rate < 250.0)
      log().warn("running at " + std::to_string(rate) + " Hz; the attitude gains assume at least 250 Hz");
  }

  void DoStep(osprey::Time t) override {
    const double dt = have_step_ ? std::clamp(osprey::to_seconds(t - last_step_), 0.0, 0.1) : 0.0;
    have_step_ = true;
    last_step_ = t;
    read_references(t);
    while (auto m = imu_.take()) descent_->add_imu(m->stamp, m->angular_velocity, m->linear_acceleration);
    const std::shared_ptr<const osprey::msg::MultibodyState> s = state_.latest();
    if (!s || !usable(*s, t) || descent_->phase() == InertialDescent::Phase::Idle) {
      hold_or_failsafe(t);
      return;
    }
    if (invalid_) {
      log().info("state valid again: tracking");
      invalid_ = false;
      in_failsafe_ = false;
      in_descent_ = false;
    }
    const mb::Model& m = *model_;
    mb::Data& data = *data_;
    const osprey::ConstStateView x(s->x);
    const Vector3d p = x.position();
    const Matrix3d R = x.rotation();
    r_ = x.joints();
    v_ = x.velocity();
    const Vector3d omega = v_.head<3>();
    const Vector3d v_world = R * v_.segment<3>(3);
    last_r_ = r_;
    descent_->anchor(s->stamp, t, R, p, v_world, omega);

    const osprey::msg::ReferenceTrajectory* ref = sample_reference_at(t, p, R);
    const osprey::ConstStateView x_ref(sample_.x);
    const Vector3d p_ref = x_ref.position();
    const Matrix3d R_ref = x_ref.rotation();
    r_ref_ = x_ref.joints();
    v_ref_ = x_ref.velocity();
    const Vector3d omega_ref = v_ref_.head<3>();
    const Vector3d v_ref_world = R_ref * v_ref_.segment<3>(3);

    // ---- feed-forward wrench on the base, reference body axes ----
    Eigen::Matrix<double, 6, 1> w_ff;
    if (ref && use_controls_) {
      w_ff.noalias() = rotor_block_ * sample_.u.head(nr_);
    } else {
      m.inverse_dynamics(data, R_ref, r_ref_, v_ref_, sample_.vdot);
      w_ff = data.generalized_forces().head<6>();
    }

    // ---- translation: desired force ----
    const Vector3d a_fb = translation_feedback(p - p_ref, v_world - v_ref_world, dt);
    Vector3d F = R_ref * w_ff.tail<3>() + mass_ * a_fb;
    F.z() = std::max(F.z(), 0.1 * mass_ * gravity_);
    const double horizontal = F.head<2>().norm(), horizontal_max = F.z() * tan_max_tilt_;
    if (horizontal > horizontal_max) F.head<2>() *= horizontal_max / horizontal;

    // ---- attitude: desired frame from the force direction and the reference heading ----
    const Matrix3d R_d = desired_attitude(F, R_ref);
    setpoint_->set_desired(R_d, R_d.transpose() * R_ref * omega_ref);
    const Vector3d e_R = 0.5 * osprey::geometry::vee(R_d.transpose() * R - R.transpose() * R_d);
    const Vector3d e_w = omega - R.transpose() * R_ref * omega_ref;
    // Attitude integral, its term bounded by attitude_integral_limit (no windup behind a saturated
    // allocation or a large commanded tilt).
    for (int i = 0; i < 3; ++i) {
      const double bound = kiR_[i] > 0 ? attitude_integral_limit_ / kiR_[i] : 0.0;
      attitude_integral_[i] = std::clamp(attitude_integral_[i] + e_R[i] * dt, -bound, bound);
    }
    const Vector3d alpha = -kR_.cwiseProduct(e_R) - kw_.cwiseProduct(e_w) - kiR_.cwiseProduct(attitude_integral_);

    // ---- feedback linearization through the locked spatial inertia at the current r ----
    m.compute_mass_matrix(data, r_);
    const auto M6 = data.mass_matrix().topLeftCorner<6, 6>();
    const Vector3d a_fb_body = R.transpose() * a_fb;
    const Vector3d tau = w_ff.head<3>() + M6.topLeftCorner<3, 3>() * alpha + M6.topRightCorner<3, 3>() * a_fb_body;
    const double T = std::max(0.0, F.dot(R.col(2)) + M6.block<1, 3>(5, 0).dot(alpha));

    const Eigen::Vector4d w(T, tau.x(), tau.y(), tau.z());
    const RotorAllocation::Result result = allocation_->allocate(w, u_);
    if (result.saturated) ++saturated_steps_;
    last_u_ = u_;
    have_command_ = true;
    publish(t, w, u_);
  }

  /// The reference at t into sample_ (or, without one, a hover at the first state's position p,
  /// level, with its heading from R); the active reference, or null.
  const osprey::msg::ReferenceTrajectory* sample_reference_at(osprey::Time t, const Vector3d& p, const Matrix3d& R) {
    const osprey::msg::ReferenceTrajectory* ref = references_.active();
    if (ref) {
      sample_reference(*ref, t, n_, sample_);
      return ref;
    }
    if (!hold_set_) {
      hold_p_ = p;
      hold_yaw_ = std::atan2(R(1, 0), R(0, 0));
      hold_set_ = true;
      log().info("no reference yet: holding the first state's position, level");
    }
    sample_.x.setZero();
    osprey::StateView hold(sample_.x);
    hold.position() = hold_p_;
    hold.quaternion() << std::cos(0.5 * hold_yaw_), 0.0, 0.0, std::sin(0.5 * hold_yaw_);
    hold.joints() = r_;
    sample_.vdot.setZero();
    return nullptr;
  }

  /// a_fb = -Kp e_p - Kd e_v - Ki int e_p (world frame), the integral advanced by dt and bounded.
  Vector3d translation_feedback(const Vector3d& e_p, const Vector3d& e_v, double dt) {
    for (int i = 0; i < 3; ++i) {
      if (ki_[i] > 0) {
        integral_[i] += e_p[i] * dt;
        const double bound = integral_limit_[i] / ki_[i];
        integral_[i] = std::clamp(integral_[i], -bound, bound);
      } else {
        integral_[i] = 0.0;
      }
    }
    return -kp_.cwiseProduct(e_p) - kd_.cwiseProduct(e_v) - ki_.cwiseProduct(integral_);
  }

  /// R_d = [b1 b2 b3]: b3 along the desired force F, the heading b1 from the reference's x axis.
  static Matrix3d desired_attitude(const Vector3d& F, const Matrix3d& R_ref) {
    const Vector3d b3 = F.normalized();
    Vector3d b2 = b3.cross(R_ref.col(0));
    Vector3d b1;
    if (b2.norm() > 1e-6) {
      b2.normalize();
      b1 = b2.cross(b3);
    } else {  // reference x axis along the force: take the heading from its y axis
      b1 = R_ref.col(1).cross(b3).normalized();
      b2 = b3.cross(b1);
    }
    Matrix3d R_d;
    R_d.col(0) = b1;
    R_d.col(1) = b2;
    R_d.col(2) = b3;
    return R_d;
  }

  void DoDeactivate() override {
    auto report = [&](const char* key, std::int64_t value) { context().report(key, osprey::Value::from_int(value)); };
    report("references_received", references_.received());
    report("references_rejected", references_.rejected());
    report("saturated_steps", saturated_steps_);
    report("stale_steps", stale_steps_);
    report("failsafe_steps", failsafe_steps_);
    report("descent_steps", descent_steps_);
    context().report("touchdown_s", osprey::Value::from_double(touchdown_s_));
  }

 private:
  bool usable(const osprey::msg::MultibodyState& s, osprey::Time t) const {
    if (!s.valid || s.x.size() != nx_ || t - s.stamp > state_timeout_ || !s.x.allFinite()) return false;
    return osprey::ConstStateView(s.x).quaternion().squaredNorm() > 1e-18;
  }

  void read_references(osprey::Time t) {
    references_.take_all(reference_, nx_, nu_, t, [this](const std::string& problem) {
      log().warn("ignoring a reference trajectory: " + problem);
    });
  }

  /// The state is missing, invalid or old. With the IMU alive: the inertial descent (fly_descent).
  /// Without: repeat the last command for stale_hold_s, then the failsafe (level-hover wrench at
  /// the last joint angles, scaled by failsafe_thrust_ratio). Before the first command nothing is
  /// published.
  void hold_or_failsafe(osprey::Time t) {
    if (!have_command_) return;
    ++stale_steps_;
    if (!invalid_) {
      invalid_ = true;
      invalid_since_ = t;
      if (!descent_->available(t))
        log().warn("state invalid or older than state_timeout_s: repeating the last command");
    }
    if (descent_->available(t)) {
      fly_descent(t);
      return;
    }
    if (t - invalid_since_ <= stale_hold_) {
      publish_allocated(t, last_u_);
      return;
    }
    if (!in_failsafe_) {
      in_failsafe_ = true;
      log().warn("state invalid for longer than stale_hold_s: failsafe (level-hover wrench x failsafe_thrust_ratio)");
      mb::Data& data = *data_;
      model_->compute_bias(data, Matrix3d::Identity(), last_r_, zero_v_);
      const Eigen::Matrix<double, 6, 1> hover = data.bias().head<6>();
      failsafe_w_ = failsafe_ratio_ * Eigen::Vector4d(hover[5], hover[0], hover[1], hover[2]);
      allocation_->allocate(failsafe_w_, failsafe_u_);
    }
    ++failsafe_steps_;
    publish(t, failsafe_w_, failsafe_u_);
  }

  /// One step of the inertial descent (inertial_descent.hpp): the geometric attitude law above on
  /// the IMU's attitude and rate, level with the last heading, the descent's acceleration as a_fb
  /// about the level-hover wrench at the last joint angles (the arm's gravity torque included),
  /// the attitude integral kept as it was; at touchdown the rotors at their minimum.
  void fly_descent(osprey::Time t) {
    ++failsafe_steps_;
    ++descent_steps_;
    const mb::Model& m = *model_;
    mb::Data& data = *data_;
    if (!in_descent_) {
      in_descent_ = true;
      log().warn(
          "state lost, IMU alive: inertial descent (hold the height for stale_hold_s, descend at "
          "descent_speed, rotors idle at touchdown)");
      m.compute_bias(data, Matrix3d::Identity(), last_r_, zero_v_);
      descent_hover_ = data.bias().head<6>();
    }
    const InertialDescent::Command& c = descent_->step(t, -ki_.z() * integral_.z());
    if (c.idle) {
      if (touchdown_s_ < 0) {
        touchdown_s_ = osprey::to_seconds(t);
        static constexpr const char* kWhy[] = {"", "impact", "vertical speed stopped", "expected time reached"};
        log().warn(std::string("inertial descent: touchdown (") + kWhy[static_cast<int>(descent_->touchdown())] +
                   "): rotors idle");
      }
      publish(t, Eigen::Vector4d::Zero(), idle_u_);
      return;
    }
    const Matrix3d R = descent_->attitude();
    const Vector3d omega = descent_->angular_velocity();
    const Vector3d F = mass_ * (c.acceleration + Vector3d(0.0, 0.0, gravity_));
    const Matrix3d R_yaw = Eigen::AngleAxisd(c.yaw, Vector3d::UnitZ()).toRotationMatrix();
    const Matrix3d R_d = desired_attitude(F, R_yaw);
    setpoint_->set_desired(R_d, Vector3d::Zero());
    const Vector3d e_R = 0.5 * osprey::geometry::vee(R_d.transpose() * R - R.transpose() * R_d);
    const Vector3d alpha = -kR_.cwiseProduct(e_R) - kw_.cwiseProduct(omega) - kiR_.cwiseProduct(attitude_integral_);
    m.compute_mass_matrix(data, last_r_);
    const auto M6 = data.mass_matrix().topLeftCorner<6, 6>();
    const Vector3d tau = descent_hover_.head<3>() + M6.topLeftCorner<3, 3>() * alpha +
                         M6.topRightCorner<3, 3>() * (R.transpose() * c.acceleration);
    const double T = std::max(0.0, F.dot(R.col(2)) + M6.block<1, 3>(5, 0).dot(alpha));
    const Eigen::Vector4d w(T, tau.x(), tau.y(), tau.z());
    if (allocation_->allocate(w, u_).saturated) ++saturated_steps_;
    publish(t, w, u_);
  }

  /// `thrust_n`: the control law's collective [N] for the attitude setpoint; NaN: that of u.
  void publish_allocated(osprey::Time t, const VectorXd& u,
                         double thrust_n = std::numeric_limits<double>::quiet_NaN()) {
    auto rotors = rotors_pool_->acquire();
    rotors->stamp = t;
    rotors->speeds_squared = u;
    rotors_.publish(std::shared_ptr<const osprey::msg::RotorCommand>(std::move(rotors)));
    if (publish_setpoint_ || attitude_setpoint_.subscriber_count() > 0) {
      auto setpoint = setpoint_pool_->acquire();
      setpoint_->fill(t, u, thrust_n, in_failsafe_, *setpoint);
      attitude_setpoint_.publish(std::shared_ptr<const osprey::msg::VehicleAttitudeSetpoint>(std::move(setpoint)));
    }
  }

  void publish(osprey::Time t, const Eigen::Vector4d& w, const VectorXd& u) {
    publish_allocated(t, u, w[0]);
    auto wrench = wrench_pool_->acquire();
    wrench->stamp = t;
    double* d = wrench->data.data();
    d[0] = w[1];
    d[1] = w[2];
    d[2] = w[3];
    d[3] = 0.0;
    d[4] = 0.0;
    d[5] = w[0];
    const Eigen::Matrix<double, 6, 1> achieved = rotor_block_ * u;
    for (int i = 0; i < 6; ++i) d[6 + i] = achieved[i];
    wrench_.publish(std::shared_ptr<const osprey::msg::Vector>(std::move(wrench)));
  }

  osprey::InputPort<osprey::msg::MultibodyState> state_{*this, "state", "estimated state x", osprey::Need::Required};
  osprey::InputPort<osprey::msg::ReferenceTrajectory> reference_{*this, "reference",
                                                                 "trajectory to track (states and controls)"};
  osprey::InputPort<osprey::msg::Imu> imu_{
      *this, "imu", "body-frame angular velocity and specific force: the inertial descent when the state is lost"};
  osprey::OutputPort<osprey::msg::RotorCommand> rotors_{*this, "rotors", "rotor speeds squared, model rotor order"};
  osprey::OutputPort<osprey::msg::Vector> wrench_{
      *this, "wrench", "commanded (torque[3], force[3]) then allocated (torque[3], force[3]) on the base, body axes"};
  osprey::OutputPort<osprey::msg::VehicleAttitudeSetpoint> attitude_setpoint_{
      *this, "attitude_setpoint",
      "desired attitude (world ENU <- base link), body rates and collective thrust (N, and 0..1 through the thrust "
      "curve) for an autopilot's attitude loop"};

  std::optional<mb::Model> model_;
  std::optional<mb::Data> data_;
  std::optional<RotorAllocation> allocation_;
  std::optional<MessagePool<osprey::msg::RotorCommand>> rotors_pool_;
  std::optional<MessagePool<osprey::msg::Vector>> wrench_pool_;
  std::optional<AttitudeSetpointOutput> setpoint_;
  std::optional<MessagePool<osprey::msg::VehicleAttitudeSetpoint>> setpoint_pool_;
  bool publish_setpoint_ = false;
  int n_ = 0, nr_ = 0, nx_ = 0, nv_ = 0, nu_ = 0;
  double mass_ = 0.0, gravity_ = 9.81;
  Eigen::MatrixXd rotor_block_;
  Vector3d kp_, kd_, ki_, integral_limit_, kR_, kw_;
  Vector3d integral_ = Vector3d::Zero();
  Vector3d kiR_ = Vector3d::Zero(), attitude_integral_ = Vector3d::Zero();
  double attitude_integral_limit_ = 6.0;
  double tan_max_tilt_ = 1.0;
  bool use_controls_ = true;
  osprey::Time state_timeout_ = 0, stale_hold_ = 0;
  double failsafe_ratio_ = 0.9;

  osprey::ReferenceQueue references_;
  osprey::ReferenceSample sample_;
  VectorXd r_, v_, r_ref_, v_ref_, zero_v_, last_r_;
  VectorXd u_, last_u_, failsafe_u_;
  Eigen::Vector4d failsafe_w_ = Eigen::Vector4d::Zero();
  std::optional<InertialDescent> descent_;
  VectorXd idle_u_;
  Eigen::Matrix<double, 6, 1> descent_hover_ = Eigen::Matrix<double, 6, 1>::Zero();
  bool in_descent_ = false;
  std::int64_t descent_steps_ = 0;
  double touchdown_s_ = -1.0;
  bool hold_set_ = false;
  Vector3d hold_p_ = Vector3d::Zero();
  double hold_yaw_ = 0.0;
  bool have_step_ = false, have_command_ = false, invalid_ = false, in_failsafe_ = false;
  osprey::Time last_step_ = 0, invalid_since_ = 0;
  std::int64_t saturated_steps_ = 0, stale_steps_ = 0, failsafe_steps_ = 0;
};

}  // namespace
}  // namespace osprey::feedback_linearization

OSPREY_PLUGIN(osprey::feedback_linearization::FeedbackLinearization)
