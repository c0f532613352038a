// The Dynamixel bus master (osprey/dynamixel/bus.hpp).
#include "osprey/dynamixel/bus.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace osprey::dynamixel {

namespace {
Time steady_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

Bus::Bus(transport::ByteTransport& transport, Time reply_timeout) : transport_(transport), timeout_(reply_timeout) {}

void Bus::finish_wait(State end) {
  if (end == State::TimedOut) {
    ++stats_.timeouts;
    for (std::size_t i = 0; i < expected_; ++i)
      if (!replies_[i].received) ++stats_.missing;
    // What is left of a reply cut short will not be completed: count it and start clean.
    while (const Packet* p = parser_.finish()) accept(*p);
    parser_.reset();
  } else if (end == State::Done) {
    ++stats_.completed;
  }
  state_ = end;
}

bool Bus::begin(std::span<const std::uint8_t> packet, std::span<const std::uint8_t> expect, Time now) {
  if (state_ == State::Waiting) finish_wait(State::TimedOut);
  expected_ = std::min(expect.size(), kMaxReplies);
  next_ = 0;
  for (std::size_t i = 0; i < expected_; ++i) {
    replies_[i].received = false;
    replies_[i].id = expect[i];
    replies_[i].error = 0;
    replies_[i].size = 0;
  }
  // Stale bytes (a late reply of an abandoned transaction) are not this transaction's replies.
  for (int reads = 0; reads < 8 && transport_.read(rx_) > 0; ++reads) {}
  parser_.reset();
  ++stats_.transactions;
  if (!transport_.write(packet)) {
    ++stats_.send_failures;
    state_ = State::Waiting;
    finish_wait(State::TimedOut);
    return false;
  }
  deadline_ = now + timeout_;
  state_ = State::Waiting;
  if (expected_ == 0) finish_wait(State::Done);
  return true;
}

void Bus::accept(const Packet& p) {
  // Replies come in the order asked for; one from a servo further down the list means those
  // before it did not answer (they will not: the bus is half-duplex and in order).
  std::size_t i = next_;
  while (i < expected_ && replies_[i].id != p.id) ++i;
  if (i >= expected_ || state_ != State::Waiting) {
    ++stats_.unexpected;
    return;
  }
  Reply& r = replies_[i];
  r.received = true;
  r.error = p.error;
  r.size = static_cast<std::uint8_t>(std::min(p.params.size(), kMaxReplyParams));
  if (r.size > 0) std::memcpy(r.params.data(), p.params.data(), r.size);
  ++stats_.replies;
  if (p.error & kErrorMask) ++stats_.error_status;
  if (p.error & kErrorAlert) ++stats_.alerts;
  next_ = i + 1;
}

Bus::State Bus::poll(Time now) {
  if (state_ != State::Waiting) return state_;
  for (int reads = 0; reads < 8; ++reads) {  // bounded: a babbling bus cannot hold the step
    const std::size_t n = transport_.read(rx_);
    if (n == 0) break;
    std::span<const std::uint8_t> input(rx_.data(), n);
    while (const Packet* p = parser_.next(input)) accept(*p);
  }
  bool all = true;
  for (std::size_t i = 0; i < expected_; ++i) all = all && replies_[i].received;
  if (all) {
    finish_wait(State::Done);
  } else if (now >= deadline_) {
    finish_wait(State::TimedOut);
  }
  return state_;
}

bool Bus::transact(std::span<const std::uint8_t> packet, std::span<const std::uint8_t> expect) {
  if (!begin(packet, expect, steady_now())) return false;
  while (poll(steady_now()) == State::Waiting) {
    const Time left = deadline_ - steady_now();
    transport_.wait_readable(std::chrono::milliseconds(std::clamp<Time>(left / 1'000'000 + 1, 0, 1000)));
  }
  return state_ == State::Done;
}

}  // namespace osprey::dynamixel
