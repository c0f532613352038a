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

/// Whether a graph must connect an input (`osprey check` refuses a graph that leaves a required
/// input unconnected).
enum class Need { Optional, Required };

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

/// A port is declared once, as a member of its component: the loader builds the descriptor's port
/// list (name, direction, message type, doc, need) from a freshly created instance's ports.
class PortBase {
 public:
  PortBase(PortOwner& owner, std::string name, PortDirection direction, const MessageTypeInfo& type, std::string doc,
           Need need)
      : name_(std::move(name)), direction_(direction), type_(&type), doc_(std::move(doc)), need_(need) {
    owner.ports_.push_back(this);
  }
  PortBase(const PortBase&) = delete;
  PortBase& operator=(const PortBase&) = delete;
  virtual ~PortBase() = default;

  const std::string& name() const { return name_; }
  PortDirection direction() const { return direction_; }
  const MessageTypeInfo& type() const { return *type_; }
  const std::string& doc() const { return doc_; }
  /// Inputs only: a graph must connect it.
  bool required() const { return need_ == Need::Required; }
  /// The port as a descriptor lists it.
  PortSpec spec() const { return PortSpec{name_, direction_, std::string(type_->name), required(), doc_}; }

 private:
  std::string name_;
  PortDirection direction_;
  const MessageTypeInfo* type_;
  std::string doc_;
  Need need_;
};

inline PortBase* PortOwner::find_port(std::string_view name) const {
  for (PortBase* p : ports_)
    if (p->name() == name) return p;
  return nullptr;
}

/// Untyped input: a bounded FIFO of unread messages plus the latest message. Thread-safe.
class InputBase : public PortBase {
 public:
  InputBase(PortOwner& owner, std::string name, const MessageTypeInfo& type, std::string doc, Need need)
      : PortBase(owner, std::move(name), PortDirection::Input, type, std::move(doc), need) {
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
  /// `doc` says what the input carries (`osprey plugins` shows it).
  InputPort(PortOwner& owner, std::string name, std::string doc = {}, Need need = Need::Optional)
      : InputBase(owner, std::move(name), message_type<T>(), std::move(doc), need) {}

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
  OutputBase(PortOwner& owner, std::string name, const MessageTypeInfo& type, std::string doc)
      : PortBase(owner, std::move(name), PortDirection::Output, type, std::move(doc), Need::Optional) {}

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
  /// `doc` says what the output publishes (`osprey plugins` shows it).
  OutputPort(PortOwner& owner, std::string name, std::string doc = {})
      : OutputBase(owner, std::move(name), message_type<T>(), std::move(doc)) {}

  void publish(std::shared_ptr<const T> message) { publish_raw(std::move(message)); }
  void publish(T message) { publish_raw(std::make_shared<const T>(std::move(message))); }
};

}  // namespace osprey
