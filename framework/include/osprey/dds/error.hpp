// Errors of the DDS layer: every failing Cyclone call becomes a DdsError that names the call and
// carries Cyclone's own text for the return code (dds_strretcode).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace osprey::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(std::string what, std::int32_t return_code);
  /// The dds_return_t Cyclone returned (negative), or 0 for errors found by osprey itself.
  std::int32_t return_code() const { return return_code_; }

 private:
  std::int32_t return_code_;
};

/// Throws DdsError("<what>: <dds_strretcode(rc)>") if rc < 0; returns rc otherwise (entity
/// handles are positive).
std::int32_t check(std::int32_t rc, const std::string& what);

}  // namespace osprey::dds
