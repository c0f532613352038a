// A Value as typed JSON (numbers, booleans, strings, lists and maps as themselves, null as null):
// the run's summary.json and run.json, and `osprey plugins --json`'s defaults.
#pragma once

#include <nlohmann/json.hpp>

#include "osprey/value.hpp"

namespace osprey {

nlohmann::ordered_json value_to_json(const Value& v);

}  // namespace osprey
