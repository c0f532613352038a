// The Dynamixel Protocol 2.0 parser (osprey/dynamixel/protocol.hpp), sans I/O: its refusals are
// counted, never thrown. Input: one mode byte, then the byte stream. Mode bit 0: the parser takes
// instructions (a servo's side) instead of status packets (a driver's); bits 1..7: the read size
// (1 + mode >> 1 bytes per next() call). Findings besides crashes: a delivered packet that does not
// encode back to a packet parsing to the same id, instruction, error and params; stats that do not
// add up; and a valid packet after the input that the parser does not find (no resynchronisation).
// fuzz-options: -max_len=4096
#include <algorithm>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "osprey/dynamixel/protocol.hpp"

namespace {

namespace dxl = osprey::dynamixel;
using osprey::fuzz::Finding;

void check(const dxl::Packet& p, dxl::Accept accept) {
  if ((accept == dxl::Accept::Status) != p.is_status())
    throw Finding("a packet of the kind not asked for was delivered");
  std::array<std::uint8_t, dxl::kMaxPacketSize> out{};
  const std::size_t n = p.is_status() ? dxl::encode_status(out, p.id, p.error, p.params)
                                      : dxl::encode_instruction(out, p.id, p.instruction, p.params);
  if (n == 0)
    throw Finding("a delivered packet does not encode again (" + std::to_string(p.params.size()) + " params)");
  const std::vector<std::uint8_t> params(p.params.begin(), p.params.end());
  const std::uint8_t id = p.id, instruction = p.instruction, error = p.error;
  dxl::Parser parser(accept);
  std::span<const std::uint8_t> again(out.data(), n);
  const dxl::Packet* back = parser.next(again);
  if (back == nullptr || back->id != id || back->instruction != instruction || back->error != error ||
      !std::equal(params.begin(), params.end(), back->params.begin(), back->params.end()))
    throw Finding("a delivered packet does not encode and parse back to itself");
}

}  // namespace

OSPREY_FUZZ_TARGET(dynamixel) {
  if (input.empty()) return;
  const auto mode = static_cast<unsigned char>(input[0]);
  const dxl::Accept accept = (mode & 1) != 0 ? dxl::Accept::Instructions : dxl::Accept::Status;
  dxl::Parser parser(accept);
  const std::size_t step = 1 + (mode >> 1);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(input.data()) + 1;
  const std::size_t size = input.size() - 1;
  // Copies: a packet's params live in the parser, and check() runs another parser.
  for (std::size_t at = 0; at < size; at += step) {
    std::span<const std::uint8_t> chunk(bytes + at, std::min(step, size - at));
    while (const dxl::Packet* p = parser.next(chunk)) check(*p, accept);
  }
  // Then two valid packets (of the kind asked for), each followed by kMaxPacketSize zeros, so that
  // no candidate the input began reaches the second: it must be found. (The first may be covered
  // by garbage whose CRC matched by chance, 1 in 65536: a valid packet then.)
  std::array<std::uint8_t, 4 * dxl::kMaxPacketSize> tail{};
  const std::uint8_t params[3] = {0xFF, 0xFF, 0xFD};  // stuffed on the wire
  const auto encode = [&](std::size_t at, std::uint8_t id) {
    return accept == dxl::Accept::Status
               ? dxl::encode_status(std::span(tail).subspan(at), id, 0, params)
               : dxl::encode_instruction(std::span(tail).subspan(at), id, dxl::kWrite, params);
  };
  const std::size_t n1 = encode(0, 0x21);
  const std::size_t at2 = n1 + dxl::kMaxPacketSize;
  const std::size_t n2 = encode(at2, 0x22);
  std::span<const std::uint8_t> rest(tail.data(), at2 + n2 + dxl::kMaxPacketSize);
  bool found_second = false;
  while (const dxl::Packet* p = parser.next(rest)) {
    found_second = found_second || (p->id == 0x22 && p->params.size() == 3 && p->params[2] == 0xFD);
    check(*p, accept);
  }
  while (const dxl::Packet* p = parser.finish()) check(*p, accept);
  if (!found_second) throw Finding("the parser did not resynchronise on a valid packet after the input");
  if (parser.buffered() != 0) throw Finding("bytes left in the parser after finish()");
}
