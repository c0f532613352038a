#include "problem_builder.hpp"

#include <algorithm>
#include <cmath>

#include "osprey/core/text.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/ocp/hover.hpp"

namespace osprey::ocp::detail {

using yaml::find_given;
using yaml::require_map;
using yaml::require_number;
using yaml::require_string;

namespace {

const std::vector<std::string> kStateKeys = {"position",        "quaternion",       "joints", "angular_velocity",
                                             "linear_velocity", "joint_velocities", "x"};
const std::vector<std::string> kStateWeightKeys = {"orientation",      "position",        "joints",
                                                   "angular_velocity", "linear_velocity", "joint_velocities"};
const std::vector<std::string> kControlWeightKeys = {"rotors", "joint_torques"};

}  // namespace

Eigen::VectorXd numbers(const Value& v, Eigen::Index size, const std::string& what, bool allow_scalar,
                        const std::string& layout) {
  const std::string expected = std::to_string(size) + " numbers" + (layout.empty() ? "" : " (" + layout + ")");
  if (v.is_number()) {
    if (!allow_scalar) throw InputError(v.where(), what + " must be a list of " + expected + ", got a single number");
    return Eigen::VectorXd::Constant(size, require_number(v, what));
  }
  if (!v.is_list())
    throw InputError(v.where(), what + " must be a list of " + expected + (allow_scalar ? " or one number" : "") +
                                    ", got " + Value::a_kind(v.kind()));
  const auto& list = v.as_list();
  if (static_cast<Eigen::Index>(list.size()) != size)
    throw InputError(v.where(), what + " must have " + expected + ", got " + std::to_string(list.size()));
  Eigen::VectorXd out(size);
  for (std::size_t i = 0; i < list.size(); ++i)
    out[static_cast<Eigen::Index>(i)] = require_number(list[i], what + "[" + std::to_string(i) + "]");
  return out;
}

Eigen::VectorXd nonnegative_numbers(const Value& v, Eigen::Index size, const std::string& what,
                                    const std::string& layout) {
  Eigen::VectorXd w = numbers(v, size, what, true, layout);
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (w[i] < 0) {
      const Value& bad = v.is_list() ? v.as_list()[static_cast<std::size_t>(i)] : v;
      throw InputError(bad.where(), what + " must be >= 0, got " + to_display_string(bad));
    }
  return w;
}

ProblemBuilder::ProblemBuilder(const DynamicsModel& model, std::string model_name, int horizon, double dt)
    : model_(model),
      model_name_(std::move(model_name)),
      N_(horizon),
      dt_(dt),
      n_(model.floating_base() ? model.nv() - 6 : 0),
      neutral_(model.nx()) {
  model.neutral(neutral_);
}

const Eigen::VectorXd& ProblemBuilder::hover_at_x0(const SourceLocation& where) {
  if (!hover_tried_) {
    hover_tried_ = true;
    try {
      hover_ = hover_controls(model_, x0_, dt_);
    } catch (const InputError& e) {
      hover_error_ = e.what();
    }
  }
  if (hover_.size() == 0) throw InputError(where, "'hover': " + hover_error_);
  return hover_;
}

Eigen::VectorXd ProblemBuilder::hover_if_any() {
  try {
    return hover_at_x0(SourceLocation{});
  } catch (const InputError&) {
    return Eigen::VectorXd();
  }
}

Eigen::VectorXd ProblemBuilder::state(const Value& v, const std::string& what) const {
  Eigen::VectorXd x = neutral_;
  if (v.is_null()) return x;
  require_map(v, what,
              "{position, quaternion, joints, angular_velocity, linear_velocity, joint_velocities} or {x: [...]}");
  check_keys(v, kStateKeys, what);
  if (const Value* flat = find_given(v, "x")) {
    if (v.as_map().size() > 1)
      throw InputError(flat->where(),
                       what + ": give either 'x' or the named parts (position, quaternion, ...), not both");
    x = numbers(*flat, model_.nx(), what + ".x", false);
    if (model_.floating_base()) {
      const double qn = x.segment<4>(3).norm();
      if (qn < 1e-9) throw InputError(flat->where(), what + ".x: the quaternion (entries 3..6) is zero");
      x.segment<4>(3) /= qn;
    }
    return x;
  }
  if (!model_.floating_base()) {
    throw InputError(v.where(), what + ": model '" + model_name_ + "' has no floating base; give the state as x: [" +
                                    std::to_string(model_.nx()) + " numbers]");
  }
  if (const Value* p = find_given(v, "position")) x.head<3>() = numbers(*p, 3, what + ".position", false, "x y z");
  if (const Value* q = find_given(v, "quaternion")) {
    Eigen::Vector4d quat = numbers(*q, 4, what + ".quaternion", false, "w x y z");
    if (quat.norm() < 1e-9) throw InputError(q->where(), what + ".quaternion (w x y z) is zero");
    x.segment<4>(3) = quat.normalized();
  }
  if (const Value* j = find_given(v, "joints")) {
    if (j->is_string()) {
      if (j->as_string() != "neutral")
        throw InputError(j->where(), what + ".joints must be a list of " + std::to_string(n_) + " angles or 'neutral'" +
                                         text::did_you_mean(j->as_string(), {"neutral"}));
    } else {
      x.segment(7, n_) = numbers(*j, n_, what + ".joints", false);
    }
  }
  if (const Value* w = find_given(v, "angular_velocity"))
    x.segment<3>(7 + n_) = numbers(*w, 3, what + ".angular_velocity", false, "body-fixed wx wy wz");
  if (const Value* nu = find_given(v, "linear_velocity"))
    x.segment<3>(10 + n_) = numbers(*nu, 3, what + ".linear_velocity", false, "body-fixed vx vy vz");
  if (const Value* rd = find_given(v, "joint_velocities"))
    x.segment(13 + n_, n_) = numbers(*rd, n_, what + ".joint_velocities", false);
  return x;
}

Eigen::VectorXd ProblemBuilder::state_weights(const Value& v, const std::string& what) const {
  const int ndx = model_.ndx();
  if (!v.is_map()) return nonnegative_numbers(v, ndx, what, "tangent order: orientation, position, joints, velocities");
  if (!model_.floating_base())
    throw InputError(v.where(), what + ": model '" + model_name_ + "' has no floating base; give one number or " +
                                    std::to_string(ndx) + " numbers");
  check_keys(v, kStateWeightKeys, what);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(ndx);
  const auto group = [&](const char* key, int offset, int size) {
    if (const Value* g = find_given(v, key)) w.segment(offset, size) = nonnegative_numbers(*g, size, what + "." + key);
  };
  group("orientation", 0, 3);
  group("position", 3, 3);
  group("joints", 6, n_);
  group("angular_velocity", 6 + n_, 3);
  group("linear_velocity", 9 + n_, 3);
  group("joint_velocities", 12 + n_, n_);
  return w;
}

Eigen::VectorXd ProblemBuilder::control_weights(const Value& v, const std::string& what) const {
  const int nu = model_.nu();
  if (!v.is_map()) return nonnegative_numbers(v, nu, what);
  if (!model_.floating_base())
    throw InputError(v.where(), what + ": model '" + model_name_ + "' has no floating base; give one number or " +
                                    std::to_string(nu) + " numbers");
  check_keys(v, kControlWeightKeys, what);
  const int rotors = nu - n_;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(nu);
  if (const Value* g = find_given(v, "rotors")) w.head(rotors) = nonnegative_numbers(*g, rotors, what + ".rotors");
  if (const Value* g = find_given(v, "joint_torques"))
    w.tail(n_) = nonnegative_numbers(*g, n_, what + ".joint_torques");
  return w;
}

Eigen::VectorXd ProblemBuilder::controls(const Value& v, const std::string& what) {
  if (v.is_string()) {
    if (v.as_string() != "hover")
      throw InputError(v.where(), what + " must be 'hover' or a list of " + std::to_string(model_.nu()) + " numbers" +
                                      text::did_you_mean(v.as_string(), {"hover"}));
    return hover_at_x0(v.where());
  }
  return numbers(v, model_.nu(), what, false, "rotor speeds squared, then joint torques");
}

int ProblemBuilder::stage_at_time(const Value& v, const std::string& what) const {
  const double t = require_number(v, what);
  const double duration = N_ * dt_;
  if (t < -1e-9 * duration || t > duration * (1 + 1e-9))
    throw InputError(v.where(), what + " = " + to_display_string(v) + " s is outside the horizon [0, " +
                                    std::to_string(duration) + "] s");
  return std::clamp(static_cast<int>(std::lround(t / dt_)), 0, N_);
}

int ProblemBuilder::frame(const Value& v, const std::string& what) const {
  const std::string name = require_string(v, what);
  const int f = model_.frame_index(name);
  if (f < 0)
    throw InputError(v.where(), what + ": the model has no frame '" + name + "'" +
                                    text::did_you_mean(name, model_.frame_names()) +
                                    "; frames: " + text::quoted_list(model_.frame_names()));
  return f;
}

}  // namespace osprey::ocp::detail
