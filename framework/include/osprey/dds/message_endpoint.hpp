// Writers and readers of osprey messages (C++ structs) on a DDS topic: a Topic, a Writer or
// Reader and the message's codec together.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "osprey/dds/codec.hpp"
#include "osprey/dds/entities.hpp"

namespace osprey::dds {

class MessageWriter {
 public:
  /// Throws InputError if `type_name` has no codec.
  MessageWriter(const Participant& participant, const std::string& topic, std::string_view type_name,
                const QosSpec& qos, IncompatibleQosHandler on_incompatible_qos = {});
  /// Publishes a C++ message of the writer's type.
  void write(const void* message) const;
  const Writer& writer() const { return writer_; }
  const Topic& topic() const { return topic_; }
  const MessageCodec& codec() const { return *codec_; }

 private:
  const MessageCodec* codec_;
  Topic topic_;
  Writer writer_;
};

using MessageSink = std::function<void(std::shared_ptr<const void> message)>;

class MessageReader {
 public:
  /// Throws InputError if `type_name` has no codec. With `sink`, every message is handed to it,
  /// converted, on Cyclone's receive thread as it arrives (and, once the reader is made, what
  /// arrived while it was being made: no sample is missed and none comes before the constructor
  /// is done with the reader); otherwise use wait() and take().
  MessageReader(const Participant& participant, const std::string& topic, std::string_view type_name,
                const QosSpec& qos, IncompatibleQosHandler on_incompatible_qos = {}, MessageSink sink = {});
  /// Takes every available sample and hands each, converted, to `sink`. Samples that fail
  /// conversion are counted in rejected() and skipped. Returns the number delivered.
  std::size_t take(const MessageSink& sink);
  /// Blocks until data is available or the timeout passes; true if data is available.
  bool wait(std::chrono::nanoseconds timeout) const;
  std::uint64_t rejected() const { return rejected_.load(); }
  /// Why the last rejected sample was rejected.
  std::string last_rejection() const;
  const Reader& reader() const { return reader_; }
  const Topic& topic() const { return topic_; }
  const MessageCodec& codec() const { return *codec_; }

 private:
  const MessageCodec* codec_;
  MessageSink sink_;
  std::atomic<bool> ready_{false};  // the constructor is done: the listener may take into sink_
  Topic topic_;
  Reader reader_;
  WaitSet waitset_;
  std::atomic<std::uint64_t> rejected_{0};
  mutable std::mutex mutex_;
  std::string last_rejection_;
};

}  // namespace osprey::dds
