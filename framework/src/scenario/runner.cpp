// Planning and running the jobs of a scenario: one `osprey run` child process per variant and
// draw, at most `parallel` at a time (docs/scenarios.md).
#include "osprey/scenario/runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ostream>
#include <random>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace osprey::scenario {
namespace fs = std::filesystem;

namespace {

/// The draws of run `seed`, as override text per key, in the scenario's order.
std::vector<std::pair<std::string, std::string>> draw_values(const Scenario& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 1);
  std::vector<std::pair<std::string, std::string>> out;
  for (const Draw& d : s.draws) {
    std::string text = d.list ? "[" : "";
    for (std::size_t c = 0; c < d.a.size(); ++c) {
      const double v = d.normal ? std::normal_distribution<double>(d.a[c], d.b[c])(rng)
                                : std::uniform_real_distribution<double>(d.a[c], d.b[c])(rng);
      text += (c ? ", " : "") + override_number(v);
    }
    if (d.list) text += "]";
    out.emplace_back(d.key, text);
  }
  return out;
}

std::vector<std::string> run_args(const Scenario& s, const Variant& v, const Job& j, const fs::path& executable,
                                  const std::vector<std::string>& drawn_sets) {
  std::vector<std::string> args = {executable.string(),
                                   "run",
                                   v.graph.string(),
                                   "--out",
                                   j.out.string(),
                                   "--log-level",
                                   "warn",
                                   "--set",
                                   "seed=" + std::to_string(j.seed)};
  if (s.duration > 0) {
    args.push_back("--duration");
    args.push_back(override_number(s.duration));
  }
  for (const auto& list : {s.sets, v.sets, drawn_sets})
    for (const auto& e : list) {
      args.push_back("--set");
      args.push_back(e);
    }
  return args;
}

/// Starts `job` with stdout and stderr to its stderr.txt.
pid_t spawn(Job& job) {
  std::vector<char*> argv;
  for (auto& arg : job.args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log = (job.out / "stderr.txt").string();
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // A process group of its own: a terminal's SIGINT goes to the runner's group only, and the
  // runner passes one signal on (a second one would make `osprey run` exit at once).
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, job.args[0].c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + job.args[0] + ": " + std::strerror(rc));
  return pid;
}

}  // namespace

std::vector<Job> plan_jobs(const Scenario& s, const fs::path& out, const fs::path& executable) {
  std::vector<Job> jobs;
  for (int i = 0; i < s.runs; ++i) {
    const std::uint64_t seed = s.seed + static_cast<std::uint64_t>(i);
    std::map<std::string, std::string> drawn;
    std::vector<std::string> drawn_sets;
    for (const auto& [key, text] : draw_values(s, seed)) {
      drawn[key] = text;
      drawn_sets.push_back(key + "=" + text);
    }
    for (const Variant& v : s.variants) {
      Job j;
      j.variant = v.name;
      j.index = i;
      j.seed = seed;
      j.drawn = drawn;
      j.out = out / "runs" / v.name / std::to_string(i);
      fs::create_directories(j.out);
      j.args = run_args(s, v, j, executable, drawn_sets);
      jobs.push_back(std::move(j));
    }
  }
  return jobs;
}

std::vector<int> run_jobs(std::vector<Job>& jobs, int parallel, std::ostream* progress, const std::atomic<int>* stop) {
  const std::size_t limit = static_cast<std::size_t>(std::max(1, parallel));
  std::size_t next = 0, done = 0;
  std::map<pid_t, std::size_t> running;
  std::vector<int> exit_codes(jobs.size(), -1);
  int passed_on = 0;  // the stop signal, once sent to the running jobs
  const auto stop_signal = [stop] { return stop ? stop->load() : 0; };
  while (done < next || (next < jobs.size() && stop_signal() == 0)) {
    while (running.size() < limit && next < jobs.size() && stop_signal() == 0) {
      running[spawn(jobs[next])] = next;
      ++next;
    }
    if (const int sig = stop_signal(); sig != 0 && passed_on == 0) {
      passed_on = sig;
      for (const auto& [pid, index] : running) ::kill(pid, sig);
    }
    int status = 0;
    // Without a stop to watch, wait; with one, look every 20 ms.
    const pid_t pid = waitpid(-1, &status, stop ? WNOHANG : 0);
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    exit_codes[it->second] = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    running.erase(it);
    ++done;
    if (progress) *progress << "\r  " << done << "/" << jobs.size() << " runs finished" << std::flush;
  }
  if (progress) *progress << "\n";
  if (next < jobs.size()) {  // stopped: the jobs that never started are not part of the result
    for (std::size_t i = next; i < jobs.size(); ++i) {
      std::error_code ignored;
      fs::remove_all(jobs[i].out, ignored);
    }
    jobs.resize(next);
    exit_codes.resize(next);
  }
  return exit_codes;
}

int ScenarioResult::without_summary() const {
  int n = 0;
  for (const VariantStats& v : variants) n += v.without_summary;
  return n;
}

ScenarioResult run_scenario(const Scenario& s, const RunOptions& options, std::ostream& report) {
  int parallel = options.parallel > 0 ? options.parallel : s.parallel;
  if (parallel <= 0) parallel = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ScenarioResult result;
  result.out = options.out;
  fs::create_directories(result.out);
  result.jobs = plan_jobs(s, result.out, options.executable);
  if (options.progress)
    *options.progress << "scenario " << s.name << ": " << result.jobs.size() << " runs (" << s.runs << " x "
                      << s.variants.size() << " variants) on " << parallel << " processes -> " << result.out.string()
                      << "\n";
  result.exit_codes = run_jobs(result.jobs, parallel, options.progress, options.stop);
  result.stopped_by = options.stop ? options.stop->load() : 0;
  result.variants = tabulate(s, result.jobs, result.exit_codes, result.out);
  write_tables(s, result.variants, result.out, report);
  return result;
}

}  // namespace osprey::scenario
