#include "osprey/dds/error.hpp"

#include <dds/dds.h>

namespace osprey::dds {

DdsError::DdsError(std::string what, std::int32_t return_code)
    : std::runtime_error(std::move(what)), return_code_(return_code) {}

std::int32_t check(std::int32_t rc, const std::string& what) {
  if (rc < 0) throw DdsError(what + ": " + dds_strretcode(rc), rc);
  return rc;
}

}  // namespace osprey::dds
