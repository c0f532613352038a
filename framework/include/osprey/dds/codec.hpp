// Conversions between osprey's C++ message structs and the C types idlc generates from
// interfaces/idl/osprey/*.idl, behind a type-erased interface so that no header outside dds/
// sees a generated type. One codec per message type that may cross a process; find_codec says
// whether a type can (osprey check uses it to validate a deployment).
//
// The DDS type name is the C++ kTypeName with '.' replaced by "::" (osprey.msg.Pose ->
// osprey::msg::Pose), the IDL module path.
#pragma once

#include <dds/dds.h>

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/message.hpp"

namespace osprey::dds {

class MessageCodec {
 public:
  virtual ~MessageCodec() = default;
  /// The C++ kTypeName, e.g. "osprey.msg.Pose".
  virtual std::string_view type_name() const = 0;
  /// The generated topic descriptor (its typename is "osprey::msg::Pose").
  virtual const dds_topic_descriptor_t& descriptor() const = 0;
  /// Calls `use` with a C sample that borrows `message`'s arrays and strings (no copy): valid
  /// only during the call, never to be freed. `message` is a C++ message of type_name().
  /// Throws DdsError if a field does not fit the IDL type (a sequence longer than 2^32 - 1).
  virtual void with_sample(const void* message, const std::function<void(const void* sample)>& use) const = 0;
  /// A new C++ message from a C sample (e.g. loaned by a reader). Samples come from the network:
  /// throws InputError naming the field if one is invalid (unknown enum value, null buffer).
  virtual std::shared_ptr<const void> from_sample(const void* sample) const = 0;
  /// One JSON object {"stamp": ..., field: value, ...} of a C++ message (no newline).
  virtual std::string to_json(const void* message) const = 0;
};

/// The codec of a message type, or nullptr when the type has no IDL type (cannot cross a process).
const MessageCodec* find_codec(std::string_view type_name);
/// Every type with a codec, sorted.
std::vector<std::string> codec_type_names();
/// "osprey.msg.Pose" -> "osprey::msg::Pose".
std::string dds_type_name(std::string_view type_name);

}  // namespace osprey::dds
