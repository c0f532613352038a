// Read access to a node's or algorithm's validated parameters.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/check.hpp"
#include "osprey/value.hpp"

namespace osprey {

/// Parameters after validation against the plugin's schema: every declared parameter is present
/// (defaults filled in), has the declared type and lies in range; Path values are absolute.
/// Asking for a name the schema does not declare is a plugin bug (InvariantError, a logic_error).
class Params {
 public:
  Params() : map_(&empty()) {}
  explicit Params(const Value& map) : map_(&map) { OSPREY_DEMAND(map.is_map(), "osprey::Params: not a map"); }

  bool contains(std::string_view name) const { return map_->find(name) != nullptr; }
  const Value& at(std::string_view name) const {
    const Value* v = map_->find(name);
    OSPREY_DEMAND(v != nullptr, "parameter '" + std::string(name) + "' is not in the schema");
    return *v;
  }
  bool get_bool(std::string_view name) const { return at(name).as_bool(); }
  std::int64_t get_int(std::string_view name) const { return at(name).as_int(); }
  double get_double(std::string_view name) const { return at(name).as_double(); }
  const std::string& get_string(std::string_view name) const { return at(name).as_string(); }
  std::vector<double> get_doubles(std::string_view name) const {
    std::vector<double> out;
    for (const Value& e : at(name).as_list()) out.push_back(e.as_double());
    return out;
  }
  /// A VectorList parameter: every vector has the schema's dimension.
  std::vector<std::vector<double>> get_vectors(std::string_view name) const {
    std::vector<std::vector<double>> out;
    for (const Value& v : at(name).as_list()) {
      std::vector<double>& e = out.emplace_back();
      for (const Value& x : v.as_list()) e.push_back(x.as_double());
    }
    return out;
  }
  std::vector<std::string> get_strings(std::string_view name) const {
    std::vector<std::string> out;
    for (const Value& e : at(name).as_list()) out.push_back(e.as_string());
    return out;
  }
  /// Where a parameter was set, for the plugin's own semantic error messages.
  const SourceLocation& where(std::string_view name) const { return at(name).where(); }
  const Value& value() const { return *map_; }

 private:
  static const Value& empty() {
    static const Value v = Value::make_map();
    return v;
  }
  const Value* map_;
};

}  // namespace osprey
