// osprey scenario FILE: M seeded randomized runs of one or more graph variants, in parallel
// processes, tabulated from each run's summary.json (docs/scenarios.md).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "osprey/format.hpp"
#include "osprey/framework/yaml_value.hpp"
#include "osprey/value.hpp"

extern char** environ;

namespace osprey::cli {
namespace {

namespace fs = std::filesystem;

/// One randomized parameter: uniform between lo and hi (component-wise for lists), or normal.
struct Draw {
  std::string key;
  bool normal = false;
  std::vector<double> a, b;  ///< lo/hi, or mean/std
  bool list = false;         ///< the value is a list (else a number)
};

struct Variant {
  std::string name;
  fs::path graph;
  std::vector<std::string> sets;
};

struct Scenario {
  std::string name;
  int runs = 10;
  std::uint64_t seed = 1;
  int parallel = 0;
  double duration = 0.0;
  std::vector<Variant> variants;
  std::vector<Draw> draws;
  std::vector<std::string> sets;
  std::vector<std::string> metrics;
  std::string success_key = "success";
};

std::string yaml_number(double v) { return format_significant(v, 9); }

/// A scalar or a flow list as override text.
std::string override_text(const Value& v) {
  if (v.is_list()) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.as_list().size(); ++i) s += (i ? ", " : "") + override_text(v.as_list()[i]);
    return s + "]";
  }
  if (v.is_bool()) return v.as_bool() ? "true" : "false";
  if (v.is_number()) return yaml_number(v.as_double());
  if (v.is_string()) return v.as_string();
  throw InputError(v.where(), "expected a number, a string, a bool or a list of them");
}

std::vector<std::string> parse_sets(const Value& v, const std::string& what) {
  if (!v.is_map()) throw InputError(v.where(), what + " must be a map {KEY: VALUE} of graph overrides");
  std::vector<std::string> out;
  for (const auto& [k, e] : v.as_map()) out.push_back(k + "=" + override_text(e));
  return out;
}

std::vector<double> numbers(const Value& v, const std::string& what) {
  std::vector<double> out;
  if (v.is_number()) return {v.as_double()};
  if (!v.is_list()) throw InputError(v.where(), what + " must be a number or a list of numbers");
  for (const Value& e : v.as_list()) {
    if (!e.is_number()) throw InputError(e.where(), what + ": expected a number");
    out.push_back(e.as_double());
  }
  return out;
}

Scenario load_scenario(const fs::path& file) {
  const Value root = load_yaml_file(file);
  if (!root.is_map()) throw InputError(root.where(), "a scenario file must be a map");
  check_keys(root,
             {"osprey_scenario", "name", "runs", "seed", "parallel", "duration", "variants", "randomize", "set",
              "metrics", "success"},
             "the scenario");
  Scenario s;
  s.name = file.stem().string();
  const fs::path dir = file.parent_path();
  if (const Value* v = root.find("name")) s.name = v->as_string();
  if (const Value* v = root.find("runs")) {
    if (!v->is_number() || v->as_double() < 1 || v->as_double() > 100000)
      throw InputError(v->where(), "'runs' must be an integer in [1, 100000]");
    s.runs = static_cast<int>(v->as_double());
  }
  if (const Value* v = root.find("seed")) s.seed = static_cast<std::uint64_t>(v->as_int());
  if (const Value* v = root.find("parallel")) s.parallel = static_cast<int>(v->as_int());
  if (const Value* v = root.find("duration")) s.duration = v->as_double();
  const Value* variants = root.find("variants");
  if (!variants || !variants->is_list() || variants->as_list().empty())
    throw InputError(variants ? variants->where() : root.where(),
                     "'variants' must be a non-empty list of {name, graph, set}");
  for (const Value& e : variants->as_list()) {
    if (!e.is_map()) throw InputError(e.where(), "a variant must be a map {name, graph, set}");
    check_keys(e, {"name", "graph", "set"}, "a variant");
    Variant var;
    const Value* name = e.find("name");
    const Value* graph = e.find("graph");
    if (!name || !name->is_string()) throw InputError(e.where(), "a variant needs a 'name'");
    if (!graph || !graph->is_string())
      throw InputError(e.where(), "variant '" + name->as_string() + "' needs a 'graph'");
    var.name = name->as_string();
    var.graph = fs::absolute(dir / graph->as_string());
    if (!fs::exists(var.graph))
      throw InputError(graph->where(), "variant '" + var.name + "': no graph file " + var.graph.string());
    if (const Value* set = e.find("set")) var.sets = parse_sets(*set, "a variant's 'set'");
    s.variants.push_back(std::move(var));
  }
  if (const Value* r = root.find("randomize")) {
    if (!r->is_map())
      throw InputError(r->where(), "'randomize' must be a map {KEY: {uniform: [LO, HI]} | {normal: [MEAN, STD]}}");
    for (const auto& [key, spec] : r->as_map()) {
      if (!spec.is_map() || spec.as_map().size() != 1)
        throw InputError(spec.where(),
                         "randomize '" + key + "': expected {uniform: [LO, HI]} or {normal: [MEAN, STD]}");
      const auto& [kind, range] = spec.as_map().front();
      if (kind != "uniform" && kind != "normal")
        throw InputError(spec.where(),
                         "randomize '" + key + "': unknown distribution '" + kind + "' (uniform or normal)");
      if (!range.is_list() || range.as_list().size() != 2)
        throw InputError(range.where(), "randomize '" + key + "': expected two entries [" +
                                            (kind == "uniform" ? "LO, HI" : "MEAN, STD") + "]");
      Draw d;
      d.key = key;
      d.normal = kind == "normal";
      d.list = range.as_list()[0].is_list();
      d.a = numbers(range.as_list()[0], "randomize '" + key + "'");
      d.b = numbers(range.as_list()[1], "randomize '" + key + "'");
      if (d.a.size() != d.b.size())
        throw InputError(range.where(), "randomize '" + key + "': both entries need the same length");
      for (std::size_t i = 0; i < d.a.size(); ++i)
        if (d.normal ? d.b[i] < 0 : d.b[i] < d.a[i])
          throw InputError(range.where(), "randomize '" + key + "': " +
                                              (d.normal ? "the standard deviation must be >= 0" : "needs LO <= HI"));
      s.draws.push_back(std::move(d));
    }
  }
  if (const Value* set = root.find("set")) s.sets = parse_sets(*set, "'set'");
  s.metrics = {"time_to_grasp_s", "tip_error_at_grasp_m", "placement_error_m", "max_tilt_deg"};
  if (const Value* m = root.find("metrics")) {
    if (!m->is_list()) throw InputError(m->where(), "'metrics' must be a list of summary keys");
    s.metrics.clear();
    for (const Value& e : m->as_list()) s.metrics.push_back(e.as_string());
  }
  if (const Value* v = root.find("success")) s.success_key = v->as_string();
  return s;
}

struct Job {
  std::string variant;
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> args;
  fs::path out;
  std::map<std::string, std::string> drawn;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string cell(double v, int digits = 3) { return std::isnan(v) ? "-" : format_fixed(v, digits); }

struct Args {
  std::string file;
  std::string out;
  int parallel = 0;
  int runs = 0;
};

int scenario(const Args& a) {
  Scenario s = load_scenario(a.file);
  if (a.runs > 0) s.runs = a.runs;
  int parallel = a.parallel > 0 ? a.parallel : s.parallel;
  if (parallel <= 0) parallel = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const fs::path out = a.out.empty() ? fs::path("out") / s.name : fs::path(a.out);
  fs::create_directories(out);
  const std::string self = fs::read_symlink("/proc/self/exe").string();

  // The same draws for every variant: run i of each variant sees the same start and mismatch.
  std::vector<Job> jobs;
  for (int i = 0; i < s.runs; ++i) {
    const std::uint64_t seed = s.seed + static_cast<std::uint64_t>(i);
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 1);
    std::map<std::string, std::string> drawn;
    std::vector<std::string> sets;
    for (const Draw& d : s.draws) {
      std::string text = d.list ? "[" : "";
      for (std::size_t c = 0; c < d.a.size(); ++c) {
        double v;
        if (d.normal)
          v = std::normal_distribution<double>(d.a[c], d.b[c])(rng);
        else
          v = std::uniform_real_distribution<double>(d.a[c], d.b[c])(rng);
        text += (c ? ", " : "") + yaml_number(v);
      }
      if (d.list) text += "]";
      drawn[d.key] = text;
      sets.push_back(d.key + "=" + text);
    }
    for (const Variant& v : s.variants) {
      Job j;
      j.variant = v.name;
      j.index = i;
      j.seed = seed;
      j.drawn = drawn;
      j.out = out / "runs" / v.name / std::to_string(i);
      fs::create_directories(j.out);
      j.args = {self,    "run",          v.graph.string(),
                "--out", j.out.string(), "--log-level",
                "warn",  "--set",        "seed=" + std::to_string(seed)};
      if (s.duration > 0) {
        j.args.push_back("--duration");
        j.args.push_back(yaml_number(s.duration));
      }
      for (const auto& list : {s.sets, v.sets, sets})
        for (const auto& e : list) {
          j.args.push_back("--set");
          j.args.push_back(e);
        }
      jobs.push_back(std::move(j));
    }
  }

  std::cerr << "scenario " << s.name << ": " << jobs.size() << " runs (" << s.runs << " x " << s.variants.size()
            << " variants) on " << parallel << " processes -> " << out.string() << "\n";
  std::size_t next = 0, done = 0;
  std::map<pid_t, std::size_t> running;
  std::vector<int> exit_codes(jobs.size(), -1);
  while (done < jobs.size()) {
    while (running.size() < static_cast<std::size_t>(parallel) && next < jobs.size()) {
      Job& j = jobs[next];
      std::vector<char*> argv;
      for (auto& arg : j.args) argv.push_back(arg.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      const std::string log = (j.out / "stderr.txt").string();
      posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, 1, 2);
      pid_t pid = 0;
      const int rc = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (rc != 0) throw std::runtime_error("cannot start " + self + ": " + std::to_string(rc));
      running[pid] = next++;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    exit_codes[it->second] = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    running.erase(it);
    ++done;
    std::cerr << "\r  " << done << "/" << jobs.size() << " runs finished" << std::flush;
  }
  std::cerr << "\n";

  // Per-run results and the per-variant table.
  std::ofstream results(out / "results.csv");
  results << "variant,run,seed,exit_code," << s.success_key;
  for (const auto& m : s.metrics) results << "," << m;
  results << ",sim_time_s,wall_time_s";
  for (const Draw& d : s.draws) results << "," << d.key;
  results << "\n";
  struct Stats {
    int runs = 0, success = 0, invalid = 0;
    std::map<std::string, std::vector<double>> values;  // metric -> values of successful runs
    double wall = 0, sim = 0;
  };
  std::map<std::string, Stats> stats;
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    const Job& j = jobs[k];
    Stats& st = stats[j.variant];
    ++st.runs;
    nlohmann::json summary;
    std::ifstream in(j.out / "summary.json");
    if (in) {
      try {
        in >> summary;
      } catch (const std::exception&) {
        summary = nlohmann::json();
      }
    }
    if (!summary.is_object()) ++st.invalid;
    const bool ok = summary.is_object() && summary.value(s.success_key, nlohmann::json(false)) == true;
    if (ok) ++st.success;
    results << j.variant << "," << j.index << "," << j.seed << "," << exit_codes[k] << "," << (ok ? 1 : 0);
    for (const auto& m : s.metrics) {
      const auto v = summary.is_object() && summary.contains(m) && summary[m].is_number() ? summary[m].get<double>()
                                                                                          : std::nan("");
      results << "," << (std::isnan(v) ? "" : yaml_number(v));
      if (ok && !std::isnan(v)) st.values[m].push_back(v);
    }
    const double sim = summary.is_object() ? summary.value("sim_time_s", 0.0) : 0.0;
    const double wall = summary.is_object() ? summary.value("wall_time_s", 0.0) : 0.0;
    st.sim += sim;
    st.wall += wall;
    results << "," << yaml_number(sim) << "," << yaml_number(wall);
    for (const Draw& d : s.draws) results << ",\"" << j.drawn.at(d.key) << "\"";
    results << "\n";
  }

  std::ofstream csv(out / "table.csv");
  std::ofstream md(out / "table.md");
  csv << "variant,runs,success_rate";
  md << "| variant | runs | success |";
  for (const auto& m : s.metrics) {
    csv << "," << m << "_median," << m << "_p90";
    md << " " << m << " median | p90 |";
  }
  csv << ",sim_per_wall\n";
  md << " sim/wall |\n|---|---|---|";
  for (std::size_t i = 0; i < s.metrics.size(); ++i) md << "---|---|";
  md << "---|\n";
  std::cout << "scenario " << s.name << " (" << s.runs << " randomized starts; medians over successful runs)\n";
  for (const Variant& v : s.variants) {
    const Stats& st = stats[v.name];
    const double rate = st.runs ? static_cast<double>(st.success) / st.runs : 0.0;
    csv << v.name << "," << st.runs << "," << yaml_number(rate);
    md << "| " << v.name << " | " << st.runs << " | " << cell(100 * rate, 1) << "% |";
    std::cout << "  " << v.name << ": success " << st.success << "/" << st.runs;
    for (const auto& m : s.metrics) {
      const auto it = st.values.find(m);
      const std::vector<double> empty;
      const auto& vals = it == st.values.end() ? empty : it->second;
      const double med = quantile(vals, 0.5), p90 = quantile(vals, 0.9);
      csv << "," << (std::isnan(med) ? "" : yaml_number(med)) << "," << (std::isnan(p90) ? "" : yaml_number(p90));
      md << " " << cell(med) << " | " << cell(p90) << " |";
      std::cout << ", " << m << " " << cell(med) << " (p90 " << cell(p90) << ")";
    }
    const double factor = st.wall > 0 ? st.sim / st.wall : 0.0;
    csv << "," << yaml_number(factor) << "\n";
    md << " " << cell(factor, 1) << " |\n";
    std::cout << ", sim/wall " << cell(factor, 1)
              << (st.invalid ? ", " + std::to_string(st.invalid) + " runs without a summary" : "") << "\n";
  }
  std::cout << "tables: " << (out / "table.md").string() << ", " << (out / "table.csv").string() << "\n";
  int failed = 0;
  for (const auto& [name, st] : stats) failed += st.invalid;
  return failed == 0 ? 0 : 1;
}

}  // namespace

void add_scenario_commands(CLI::App& app, Action& selected) {
  static Args args;
  CLI::App* sub = add_command(app, "scenario", "Run M seeded randomized starts of graph variants in parallel; tabulate",
                              selected, [] { return scenario(args); });
  sub->add_option("file", args.file, "Scenario file (YAML, docs/scenarios.md)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", args.out, "Output folder (default out/<name>)");
  sub->add_option("--parallel", args.parallel, "Processes (default: the file's, else the core count)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--runs", args.runs, "Randomized starts M (default: the file's)")->check(CLI::PositiveNumber);
}

}  // namespace osprey::cli
