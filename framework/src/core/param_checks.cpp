#include "param_checks.hpp"

#include <cmath>

#include "osprey/check.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/message.hpp"

namespace osprey::detail {
namespace {

std::string number_text(double x) {
  std::string out;
  append_number(out, x);
  return out;
}

bool in_range(const ParamSpec& s, double x) {
  return std::isfinite(x) && (!s.min || x >= *s.min) && (!s.max || x <= *s.max);
}

std::string range_text(const ParamSpec& s) {
  if (s.min && s.max) return "[" + number_text(*s.min) + ", " + number_text(*s.max) + "]";
  if (s.min) return ">= " + number_text(*s.min);
  return "<= " + number_text(*s.max);
}

/// One vector of a VectorList, its numbers as doubles.
Value check_vector(const ParamSpec& s, const Value& e, const std::string& at, std::vector<std::string>& errors) {
  const std::size_t dimension = s.dimension.value_or(0);
  if (!e.is_list() || e.as_list().size() != dimension) {
    errors.push_back(at + " must be a list of " + std::to_string(dimension) + " numbers, got " + to_display_string(e));
    return e;
  }
  Value out = Value::make_list();
  out.set_where(e.where());
  for (std::size_t j = 0; j < dimension; ++j) {
    const Value& x = e.as_list()[j];
    const std::string element = at + "[" + std::to_string(j) + "]";
    if (!x.is_number() || !std::isfinite(x.as_double())) {
      errors.push_back(element + " must be a finite number, got " + to_display_string(x));
      continue;
    }
    if (!in_range(s, x.as_double()))
      errors.push_back(element + " = " + to_display_string(x) + " is out of range " + range_text(s));
    check_multiple(s, x, element, errors);
    Value d = Value::from_double(x.as_double());
    d.set_where(x.where());
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace

void check_multiple(const ParamSpec& spec, const Value& v, const std::string& at, std::vector<std::string>& errors) {
  if (!spec.multiple || !v.is_number()) return;
  const double step = *spec.multiple;
  OSPREY_DEMAND(step > 0 && std::isfinite(step), "parameter '" + spec.name + "': multiple_of needs a step > 0");
  const double ratio = v.as_double() / step;
  // Decimal steps (0.01) are not exact in binary: a relative tolerance on the ratio.
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * std::max(1.0, std::abs(ratio)))
    errors.push_back(at + " = " + to_display_string(v) + " is not a multiple of " + number_text(step));
}

void check_multiples(const ParamSpec& spec, const Value& v, const std::string& at, std::vector<std::string>& errors) {
  if (!spec.multiple) return;
  if (spec.type == ParamType::Int || spec.type == ParamType::Double) {
    check_multiple(spec, v, at, errors);
  } else if (spec.type == ParamType::DoubleList && v.is_list()) {
    for (std::size_t i = 0; i < v.as_list().size(); ++i)
      check_multiple(spec, v.as_list()[i], at + ": element " + std::to_string(i), errors);
  }
}

Value check_vector_list(const ParamSpec& spec, const Value& v, const std::string& at,
                        std::vector<std::string>& errors) {
  OSPREY_DEMAND(spec.dimension.value_or(0) > 0, "parameter '" + spec.name + "': a list of vectors needs a dimension");
  const std::string shape = "a list of vectors of " + std::to_string(spec.dimension.value_or(0)) + " numbers";
  if (!v.is_list()) {
    errors.push_back(at + " must be " + shape + ", e.g. [[1, 2, 3], [4, 5, 6]], got " + to_display_string(v));
    return v;
  }
  Value out = Value::make_list();
  out.set_where(v.where());
  for (std::size_t i = 0; i < v.as_list().size(); ++i)
    out.push_back(check_vector(spec, v.as_list()[i], at + ": vector " + std::to_string(i), errors));
  if (spec.size && v.as_list().size() != *spec.size)
    errors.push_back(at + " must have " + std::to_string(*spec.size) + " vectors, got " +
                     std::to_string(v.as_list().size()));
  return out;
}

}  // namespace osprey::detail
