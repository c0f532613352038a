// Typed ports. Intra-process delivery is zero-copy: a published message is a shared_ptr<const T>
// that every connected input shares; nobody copies or mutates it after publication.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "osprey/descriptor.hpp"
#include "osprey/message.hpp"

namespace osprey {

class PortBase;

/// Holds the ports a component declares as members; base of Component.
class PortOwner {
 public:
  PortOwner() = default;
  PortOwner(const PortOwner&) = delete;
  PortOwner& operator=(const PortOwner&) = delete;
  virtual ~PortOwner() = default;

  const std::vector<PortBase*>& ports() const { return ports_; }
  PortBase* find_port(std::string_view name) const;

 private:
  friend class PortBase;
  std::vector<PortBase*> ports_;
};

class PortBase {
 public:
  PortBase(PortOwner& owner, std::string name, PortDirection direction, const MessageTypeInfo& type)
      : name_(std::move(name)), direction_(direction), type_(&type) {
    owner.ports_.push_back(this);
  }
  PortBase(const PortBase&) = delete;
  PortBase& operator=(const PortBase&) = delete;
  virtual ~PortBase() = default;

  const std::string& name() const { return name_; }
  PortDirection direction() const { return direction_; }
  const MessageTypeInfo& type() const { return *type_; }

 private:
  std::string name_;
  PortDirection direction_;
  const MessageTypeInfo* type_;
};

inline PortBase* PortOwner::find_port(std::string_view name) const {
  for (PortBase* p : ports_)
    if (p->name() == name) return p;
  return nullptr;
}

/// Untyped input: a bounded FIFO of unread messages plus the latest message. Thread-safe.
class InputBase : public PortBase {
 public:
  InputBase(PortOwner& owner, std::string name, const MessageTypeInfo& type)
      : PortBase(owner, std::move(name), PortDirection::Input, type) {
    ring_.resize(1);
  }

  /// Host side: sets the queue depth (unread messages kept; the oldest is dropped beyond it).
  void set_depth(std::size_t depth) {
    std::lock_guard lock(mutex_);
    ring_.assign(depth == 0 ? 1 : depth, nullptr);
    head_ = count_ = 0;
  }
  std::size_t depth() const { return ring_.size(); }

  /// Writer side (host, outputs, network bridges): delivers a message.
  void deliver(std::shared_ptr<const void> message) {
    std::lock_guard lock(mutex_);
    const std::size_t cap = ring_.size();
    if (count_ == cap) {
      head_ = (head_ + 1) % cap;
      --count_;
      ++dropped_;
    }
    ring_[(head_ + count_) % cap] = message;
    ++count_;
    ++received_;
    latest_ = std::move(message);
  }

  /// Host side: drops every held message (before the writers' libraries may go away).
  void clear() {
    std::lock_guard lock(mutex_);
    for (auto& m : ring_) m.reset();
    latest_.reset();
    head_ = count_ = 0;
  }
  bool connected() const { return connected_; }
  void mark_connected() { connected_ = true; }
  std::uint64_t received() const {
    std::lock_guard lock(mutex_);
    return received_;
  }
  std::uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }
  std::size_t unread() const {
    std::lock_guard lock(mutex_);
    return count_;
  }

 protected:
  std::shared_ptr<const void> latest_raw() const {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  std::shared_ptr<const void> take_raw() {
    std::lock_guard lock(mutex_);
    if (count_ == 0) return nullptr;
    std::shared_ptr<const void> m = std::move(ring_[head_]);
    head_ = (head_ + 1) % ring_.size();
    --count_;
    return m;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<const void>> ring_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::shared_ptr<const void> latest_;
  std::uint64_t received_ = 0;
  std::uint64_t dropped_ = 0;
  bool connected_ = false;
};

template <Message T>
class InputPort : public InputBase {
 public:
  InputPort(PortOwner& owner, std::string name) : InputBase(owner, std::move(name), message_type<T>()) {}

  /// The most recent message, or nullptr if none has arrived yet. Does not consume.
  std::shared_ptr<const T> latest() const { return std::static_pointer_cast<const T>(latest_raw()); }
  /// The oldest unread message, or nullptr. Consumes it.
  std::shared_ptr<const T> take() { return std::static_pointer_cast<const T>(take_raw()); }
};

class OutputBase;

/// Observer of everything an output publishes (recorder, network bridge). Must be thread-safe
/// when the executor runs in real time.
class OutputTap {
 public:
  virtual ~OutputTap() = default;
  virtual void on_message(const OutputBase& port, const std::shared_ptr<const void>& message) = 0;
};

class OutputBase : public PortBase {
 public:
  OutputBase(PortOwner& owner, std::string name, const MessageTypeInfo& type)
      : PortBase(owner, std::move(name), PortDirection::Output, type) {}

  /// Host side, before activation.
  void connect(InputBase& input) {
    subscribers_.push_back(&input);
    input.mark_connected();
  }
  void add_tap(OutputTap& tap) { taps_.push_back(&tap); }
  std::size_t subscriber_count() const { return subscribers_.size(); }
  std::uint64_t published() const { return published_; }

  void publish_raw(const std::shared_ptr<const void>& message) {
    ++published_;
    for (InputBase* in : subscribers_) in->deliver(message);
    for (OutputTap* tap : taps_) tap->on_message(*this, message);
  }

 private:
  std::vector<InputBase*> subscribers_;
  std::vector<OutputTap*> taps_;
  std::uint64_t published_ = 0;  // written by the owning node's thread only
};

template <Message T>
class OutputPort : public OutputBase {
 public:
  OutputPort(PortOwner& owner, std::string name) : OutputBase(owner, std::move(name), message_type<T>()) {}

  void publish(std::shared_ptr<const T> message) { publish_raw(std::move(message)); }
  void publish(T message) { publish_raw(std::make_shared<const T>(std::move(message))); }
};

/// Declares a port in a descriptor from its message type.
template <Message T>
PortSpec input_spec(std::string name, std::string doc, bool required = false) {
  return PortSpec{std::move(name), PortDirection::Input, std::string(T::kTypeName), required, std::move(doc)};
}
template <Message T>
PortSpec output_spec(std::string name, std::string doc) {
  return PortSpec{std::move(name), PortDirection::Output, std::string(T::kTypeName), false, std::move(doc)};
}

}  // namespace osprey
