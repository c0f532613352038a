// osprey model info / eval / simulate: JSON views of a multibody model, for users debugging a
// model and for cross-checking with other tools. Uses the framework's multibody library directly.
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/thrust_curve.hpp"
#include "osprey/value.hpp"

namespace osprey::cli {
namespace {

namespace mb = osprey::multibody;
using Json = nlohmann::ordered_json;

struct ModelArgs {
  std::string model, q, v, u, csv;
  double dt = 0.0;
  long long steps = 1;
};

mb::Model load(const std::string& file) {
  try {
    return mb::Model(mb::load_model(file));
  } catch (const mb::ModelError& e) {
    throw InputError(e.what());
  }
}

/// Parses "1 2.5, -3" into exactly `expected` finite numbers.
Eigen::VectorXd parse_numbers(const std::string& text, Eigen::Index expected, const std::string& option,
                              const std::string& layout) {
  std::vector<double> values;
  std::string token;
  std::stringstream ss(text);
  while (ss >> token) {
    std::size_t start = 0;
    while (start <= token.size()) {
      const std::size_t comma = token.find(',', start);
      const std::string part = token.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!part.empty()) {
        double d = 0;
        const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), d);
        if (ec != std::errc() || end != part.data() + part.size() || !std::isfinite(d))
          throw InputError(option + ": element " + std::to_string(values.size() + 1) + " '" + part +
                           "' is not a finite number");
        values.push_back(d);
      }
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (static_cast<Eigen::Index>(values.size()) != expected)
    throw InputError(option + ": expected " + std::to_string(expected) + " numbers (" + layout + "), got " +
                     std::to_string(values.size()));
  return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

Json vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}
Json rows(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) j.push_back(vec(m.row(i).transpose()));
  return j;
}
Json quaternion(const Eigen::Matrix3d& R) {
  const Eigen::Vector4d q = geometry::wxyz_from_rotation(R);
  return vec(q);
}

std::string q_layout(int n) { return "px py pz qw qx qy qz" + std::string(n ? " r1 .. r" + std::to_string(n) : ""); }
std::string v_layout(int n) { return "wx wy wz vx vy vz" + std::string(n ? " rd1 .. rd" + std::to_string(n) : ""); }

mb::State parse_state(const mb::Model& m, const ModelArgs& a) {
  const int n = m.num_joints();
  const Eigen::VectorXd q = parse_numbers(a.q, 7 + n, "--q", q_layout(n));
  const Eigen::VectorXd v = parse_numbers(a.v, 6 + n, "--v", v_layout(n));
  const double qn = q.segment<4>(3).norm();
  if (qn < 1e-9) throw InputError("--q: the quaternion (qw qx qy qz) is zero");
  mb::State s = m.neutral_state();
  s.g.p = q.head<3>();
  s.g.R = geometry::rotation_from_wxyz(q[3], q[4], q[5], q[6]);
  s.r = q.tail(n);
  s.v = v;
  return s;
}

Json state_json(const mb::State& s) {
  Json q = vec(s.g.p);
  for (double c : quaternion(s.g.R)) q.push_back(c);
  for (Eigen::Index i = 0; i < s.r.size(); ++i) q.push_back(s.r[i]);
  return Json{{"q", q}, {"v", vec(s.v)}};
}

int info(const ModelArgs& a) {
  const mb::Model m = load(a.model);
  const mb::RobotDescription& d = m.description();
  Json j;
  j["name"] = d.name;
  j["source"] = d.source;
  j["nq"] = 7 + m.num_joints();
  j["nv"] = m.num_velocities();
  j["nu"] = m.num_controls();
  j["ndx"] = m.num_tangent();
  j["mass"] = m.total_mass();
  j["tip_frame"] = d.tip_frame;
  Json bodies = Json::array();
  for (const auto& b : d.bodies) {
    Json e{{"name", b.name},
           {"mass", b.inertia.mass},
           {"com", vec(b.inertia.com)},
           {"inertia", rows(b.inertia.rotational)}};
    if (b.parent >= 0) {
      e["parent"] = d.bodies[static_cast<std::size_t>(b.parent)].name;
      e["joint"] = {
          {"name", b.joint_name},      {"type", b.joint_type == mb::JointType::kRevolute ? "revolute" : "prismatic"},
          {"axis", vec(b.joint_axis)}, {"origin_xyz", vec(b.joint_origin.p)},
          {"lower", b.position_lower}, {"upper", b.position_upper},
          {"effort", b.effort_limit}};
    }
    bodies.push_back(e);
  }
  j["bodies"] = bodies;
  Json frames = Json::array();
  for (const auto& f : d.frames) frames.push_back(f.name);
  j["frames"] = frames;
  Json rotors = Json::array();
  for (const auto& r : d.rotors)
    rotors.push_back({{"name", r.name},
                      {"position", vec(r.position)},
                      {"axis", vec(r.axis)},
                      {"spin", r.spin},
                      {"k_t", r.thrust_constant},
                      {"k_m", r.moment_constant},
                      {"min_speed", r.min_speed},
                      {"max_speed", r.max_speed}});
  j["rotors"] = rotors;
  // PX4's thrust curve of the collective (docs/frames.md): THR_MDL_FAC and the thrust at full throttle.
  const mb::ThrustCurve curve = mb::ThrustCurve::collective(m);
  j["thrust_curve"] = {{"thr_mdl_fac", curve.factor()}, {"max_thrust", curve.max_thrust()}};
  j["B"] = rows(m.control_matrix());
  j["u_min"] = vec(m.control_lower_bound());
  j["u_max"] = vec(m.control_upper_bound());
  mb::Data data = m.create_data();
  try {
    j["hover_u"] = vec(m.hover_controls(data, m.neutral_state().r));
  } catch (const mb::ModelError& e) {
    j["hover_u"] = nullptr;
    j["hover_error"] = e.what();
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}

int eval(const ModelArgs& a) {
  const mb::Model m = load(a.model);
  const mb::State s = parse_state(m, a);
  mb::Data data = m.create_data();
  m.compute_mass_matrix(data, s.r);
  m.compute_bias(data, s.g.R, s.r, s.v);
  Json j;
  j["nv"] = m.num_velocities();
  j["nu"] = m.num_controls();
  j["M"] = rows(data.mass_matrix());
  j["b"] = vec(data.bias());
  j["B"] = rows(m.control_matrix());
  if (!a.u.empty()) {
    const Eigen::VectorXd u = parse_numbers(a.u, m.num_controls(), "--u", "rotor speeds squared, then joint torques");
    m.forward_dynamics(data, s.g.R, s.r, s.v, u);
    j["vdot"] = vec(data.acceleration());
  }
  m.forward_kinematics(data, s.g, s.r);
  const geometry::Pose tip = m.frame_pose(data, m.tip_frame_id());
  j["tip"] = {{"frame", m.description().tip_frame}, {"position", vec(tip.p)}, {"quaternion", quaternion(tip.R)}};
  j["com"] = vec(m.center_of_mass(data, s.g, s.r));
  j["mass"] = m.total_mass();
  std::cout << j.dump(2) << "\n";
  return 0;
}

int simulate(const ModelArgs& a) {
  const mb::Model m = load(a.model);
  if (!(a.dt > 0) || !std::isfinite(a.dt) || a.dt > 1.0) throw InputError("--dt: expected a step in (0, 1] s");
  if (a.steps < 0 || a.steps > 100'000'000) throw InputError("--steps: expected 0 .. 100000000");
  mb::State s = parse_state(m, a);
  const Eigen::VectorXd u = parse_numbers(a.u, m.num_controls(), "--u", "rotor speeds squared, then joint torques");
  mb::Data data = m.create_data();
  std::ofstream csv;
  if (!a.csv.empty()) {
    csv.open(a.csv);
    if (!csv) throw InputError("--csv: cannot write '" + a.csv + "'");
    csv << "t,px,py,pz,qw,qx,qy,qz";
    for (int i = 0; i < m.num_joints(); ++i) csv << ",r" << i + 1;
    csv << ",wx,wy,wz,vx,vy,vz";
    for (int i = 0; i < m.num_joints(); ++i) csv << ",rd" << i + 1;
    csv << "\n";
    csv.precision(17);
  }
  const auto write_row = [&](long long k) {
    if (!csv.is_open()) return;
    const Eigen::Vector4d q = geometry::wxyz_from_rotation(s.g.R);
    csv << static_cast<double>(k) * a.dt << ',' << s.g.p[0] << ',' << s.g.p[1] << ',' << s.g.p[2];
    for (int i = 0; i < 4; ++i) csv << ',' << q[i];
    for (Eigen::Index i = 0; i < s.r.size(); ++i) csv << ',' << s.r[i];
    for (Eigen::Index i = 0; i < s.v.size(); ++i) csv << ',' << s.v[i];
    csv << "\n";
  };
  write_row(0);
  for (long long k = 0; k < a.steps; ++k) {
    m.step(data, s, u, a.dt, s);
    write_row(k + 1);
    if (!s.v.allFinite() || !s.g.p.allFinite())
      throw std::runtime_error("the state became non-finite at step " + std::to_string(k + 1) + " (t = " +
                               std::to_string(static_cast<double>(k + 1) * a.dt) + " s); try a smaller --dt");
  }
  Json j = state_json(s);
  j["t"] = static_cast<double>(a.steps) * a.dt;
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace

void add_model_commands(CLI::App& app, Action& selected) {
  CLI::App* model = app.add_subcommand("model", "Multibody model tools (JSON to stdout)");
  model->require_subcommand(1);
  static ModelArgs args;
  const auto add_model_option = [](CLI::App* sub) {
    sub->add_option("--model", args.model, "Model YAML (URDF + rotors)")->required()->check(CLI::ExistingFile);
  };
  CLI::App* info_cmd =
      add_command(*model, "info", "Sizes, masses, links, actuators, B", selected, [] { return info(args); });
  add_model_option(info_cmd);
  CLI::App* eval_cmd =
      add_command(*model, "eval", "M, b, B, vdot, tip pose, COM at a state", selected, [] { return eval(args); });
  add_model_option(eval_cmd);
  eval_cmd->add_option("--q", args.q, "px py pz qw qx qy qz r1 .. rn (base link pose in world, joints)")->required();
  eval_cmd->add_option("--v", args.v, "wx wy wz vx vy vz rd1 .. rdn (body-fixed at the base link)")->required();
  eval_cmd->add_option("--u", args.u, "controls: rotor speeds squared, then joint torques");
  CLI::App* sim_cmd = add_command(*model, "simulate", "Final state after K steps of the discrete dynamics (5)-(7)",
                                  selected, [] { return simulate(args); });
  add_model_option(sim_cmd);
  sim_cmd->add_option("--q", args.q, "initial px py pz qw qx qy qz r1 .. rn")->required();
  sim_cmd->add_option("--v", args.v, "initial wx wy wz vx vy vz rd1 .. rdn")->required();
  sim_cmd->add_option("--u", args.u, "constant controls")->required();
  sim_cmd->add_option("--dt", args.dt, "step [s]")->required();
  sim_cmd->add_option("--steps", args.steps, "number of steps K")->required();
  sim_cmd->add_option("--csv", args.csv, "write the whole trajectory here");
}

}  // namespace osprey::cli
