// The parser's default message table (osprey/mavlink/messages.hpp). Written by hand from the MAVLink
// common dialect definitions: Debian packages no MAVLink library.
#include "osprey/mavlink/messages.hpp"

#include <algorithm>

namespace osprey::mavlink {

const std::array<MessageInfo, 16>& common_messages() {
  static const std::array<MessageInfo, 16> table = [] {
    std::array<MessageInfo, 16> t{};
    std::size_t i = 0;
    for_each_message_type([&]<class M>() { t[i++] = M::kInfo; });
    std::sort(t.begin(), t.end(), [](const MessageInfo& a, const MessageInfo& b) { return a.id < b.id; });
    return t;
  }();
  return table;
}

const MessageInfo* find_message(const MessageInfo* table, std::size_t count, std::uint32_t id) {
  const MessageInfo* end = table + count;
  const MessageInfo* it =
      std::lower_bound(table, end, id, [](const MessageInfo& info, std::uint32_t key) { return info.id < key; });
  return it != end && it->id == id ? it : nullptr;
}

}  // namespace osprey::mavlink
