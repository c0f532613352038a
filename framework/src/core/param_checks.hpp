// Parameter rules beyond a value's type (validate_params, graph_validate.cpp): the "multiple of"
// rule and the list-of-vectors type. Private to framework/src/core.
#pragma once

#include <string>
#include <vector>

#include "osprey/descriptor.hpp"
#include "osprey/value.hpp"

namespace osprey::detail {

/// Appends "AT = X is not a multiple of K" (AT names the parameter, or one of its list numbers)
/// when `spec` has a multiple_of rule that the number `v` breaks.
void check_multiple(const ParamSpec& spec, const Value& v, const std::string& at, std::vector<std::string>& errors);

/// check_multiple on an Int or Double value, or on every number of a DoubleList value.
void check_multiples(const ParamSpec& spec, const Value& v, const std::string& at, std::vector<std::string>& errors);

/// A VectorList value: a list of vectors of spec.dimension finite numbers each, every number in
/// range and a multiple when the spec says so; spec.size vectors when fixed. Appends one error per
/// fault (`at` names the parameter) and returns the value with its numbers as doubles.
Value check_vector_list(const ParamSpec& spec, const Value& v, const std::string& at, std::vector<std::string>& errors);

}  // namespace osprey::detail
