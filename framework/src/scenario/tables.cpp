// Tabulating a scenario's runs from their summary.json files: results.csv (one row per run),
// table.csv and table.md (per variant), and the lines `osprey scenario` prints (docs/scenarios.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "osprey/format.hpp"
#include "osprey/scenario/runner.hpp"

namespace osprey::scenario {
namespace fs = std::filesystem;

namespace {

std::string cell(double v, int digits = 3) { return std::isnan(v) ? "-" : format_fixed(v, digits); }

std::string number_or_empty(double v) { return std::isnan(v) ? "" : override_number(v); }

/// The run's summary.json, or null when it is missing or unreadable.
nlohmann::json read_summary(const fs::path& file) {
  nlohmann::json summary;
  std::ifstream in(file);
  if (!in) return summary;
  try {
    in >> summary;
  } catch (const std::exception&) {
    summary = nlohmann::json();
  }
  return summary;
}

void write_results_header(std::ofstream& results, const Scenario& s) {
  results << "variant,run,seed,exit_code," << s.success_key;
  for (const auto& m : s.metrics) results << "," << m;
  results << ",sim_time_s,wall_time_s";
  for (const Draw& d : s.draws) results << "," << d.key;
  results << "\n";
}

/// Adds one run to `st` and writes its row.
void add_run(const Scenario& s, const Job& j, int exit_code, VariantStats& st, std::ofstream& results) {
  ++st.runs;
  const nlohmann::json summary = read_summary(j.out / "summary.json");
  const bool valid = summary.is_object();
  if (!valid) ++st.without_summary;
  const bool ok = valid && summary.value(s.success_key, nlohmann::json(false)) == true;
  if (ok) ++st.success;
  results << j.variant << "," << j.index << "," << j.seed << "," << exit_code << "," << (ok ? 1 : 0);
  for (const auto& m : s.metrics) {
    const double v = valid && summary.contains(m) && summary[m].is_number() ? summary[m].get<double>() : std::nan("");
    results << "," << number_or_empty(v);
    if (ok && !std::isnan(v)) st.values[m].push_back(v);
  }
  const double sim = valid ? summary.value("sim_time_s", 0.0) : 0.0;
  const double wall = valid ? summary.value("wall_time_s", 0.0) : 0.0;
  st.sim_time_s += sim;
  st.wall_time_s += wall;
  results << "," << override_number(sim) << "," << override_number(wall);
  for (const Draw& d : s.draws) results << ",\"" << j.drawn.at(d.key) << "\"";
  results << "\n";
}

}  // namespace

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::vector<VariantStats> tabulate(const Scenario& s, const std::vector<Job>& jobs, const std::vector<int>& exit_codes,
                                   const fs::path& out) {
  std::vector<VariantStats> stats;
  for (const Variant& v : s.variants) {
    VariantStats st;
    st.name = v.name;
    stats.push_back(std::move(st));
  }
  std::ofstream results(out / "results.csv");
  write_results_header(results, s);
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    const auto it =
        std::find_if(stats.begin(), stats.end(), [&](const VariantStats& e) { return e.name == jobs[k].variant; });
    add_run(s, jobs[k], exit_codes[k], *it, results);
  }
  return stats;
}

void write_tables(const Scenario& s, const std::vector<VariantStats>& stats, const fs::path& out,
                  std::ostream& report) {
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
  report << "scenario " << s.name << " (" << s.runs << " randomized starts; medians over successful runs)\n";
  for (const VariantStats& st : stats) {
    csv << st.name << "," << st.runs << "," << override_number(st.success_rate());
    md << "| " << st.name << " | " << st.runs << " | " << cell(100 * st.success_rate(), 1) << "% |";
    report << "  " << st.name << ": success " << st.success << "/" << st.runs;
    for (const auto& m : s.metrics) {
      const auto it = st.values.find(m);
      const std::vector<double> vals = it == st.values.end() ? std::vector<double>() : it->second;
      const double med = quantile(vals, 0.5), p90 = quantile(vals, 0.9);
      csv << "," << number_or_empty(med) << "," << number_or_empty(p90);
      md << " " << cell(med) << " | " << cell(p90) << " |";
      report << ", " << m << " " << cell(med) << " (p90 " << cell(p90) << ")";
    }
    const double factor = st.wall_time_s > 0 ? st.sim_time_s / st.wall_time_s : 0.0;
    csv << "," << override_number(factor) << "\n";
    md << " " << cell(factor, 1) << " |\n";
    report << ", sim/wall " << cell(factor, 1)
           << (st.without_summary ? ", " + std::to_string(st.without_summary) + " runs without a summary" : "") << "\n";
  }
  report << "tables: " << (out / "table.md").string() << ", " << (out / "table.csv").string() << "\n";
}

}  // namespace osprey::scenario
