#include "osprey/dds/message_endpoint.hpp"

#include "osprey/core/text.hpp"
#include "osprey/dds/error.hpp"
#include "osprey/value.hpp"

namespace osprey::dds {
namespace {

const MessageCodec& require_codec(std::string_view type_name, const std::string& topic) {
  if (const MessageCodec* c = find_codec(type_name)) return *c;
  throw InputError("topic '" + topic + "': message type '" + std::string(type_name) +
                   "' has no IDL type, so it cannot cross a process" +
                   text::did_you_mean(type_name, codec_type_names()) +
                   "; types with one: " + text::quoted_list(codec_type_names()));
}

// Samples taken per dds_take call (loaned: no copy inside Cyclone).
constexpr std::size_t kTakeBatch = 16;

}  // namespace

MessageWriter::MessageWriter(const Participant& participant, const std::string& topic, std::string_view type_name,
                             const QosSpec& qos, IncompatibleQosHandler on_incompatible_qos)
    : codec_(&require_codec(type_name, topic)),
      topic_(participant, codec_->descriptor(), topic),
      writer_(participant, topic_, Qos(qos), std::move(on_incompatible_qos)) {}

void MessageWriter::write(const void* message) const {
  codec_->with_sample(message, [this](const void* sample) { writer_.write(sample); });
}

MessageReader::MessageReader(const Participant& participant, const std::string& topic, std::string_view type_name,
                             const QosSpec& qos, IncompatibleQosHandler on_incompatible_qos, MessageSink sink)
    : codec_(&require_codec(type_name, topic)),
      sink_(std::move(sink)),
      topic_(participant, codec_->descriptor(), topic),
      reader_(participant, topic_, Qos(qos), std::move(on_incompatible_qos),
              sink_ ? DataAvailableHandler([this] {
                if (ready_.load()) take(sink_);
              })
                    : DataAvailableHandler{}),
      waitset_(participant) {
  waitset_.attach(reader_);
  if (sink_) {
    ready_.store(true);
    take(sink_);  // what arrived before `ready_`
  }
}

std::size_t MessageReader::take(const MessageSink& sink) {
  std::size_t delivered = 0;
  while (true) {
    void* samples[kTakeBatch] = {};
    dds_sample_info_t infos[kTakeBatch];
    const int n = check(dds_take(reader_.handle(), samples, infos, kTakeBatch, kTakeBatch), "dds_take");
    if (n <= 0) break;
    std::vector<std::shared_ptr<const void>> converted;
    converted.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      try {
        converted.push_back(codec_->from_sample(samples[i]));
      } catch (const std::exception& e) {
        ++rejected_;
        std::lock_guard lock(mutex_);
        last_rejection_ = e.what();
      }
    }
    check(dds_return_loan(reader_.handle(), samples, n), "dds_return_loan");
    for (auto& m : converted) {
      sink(std::move(m));
      ++delivered;
    }
    if (static_cast<std::size_t>(n) < kTakeBatch) break;
  }
  return delivered;
}

bool MessageReader::wait(std::chrono::nanoseconds timeout) const { return waitset_.wait(timeout) > 0; }

std::string MessageReader::last_rejection() const {
  std::lock_guard lock(mutex_);
  return last_rejection_;
}

}  // namespace osprey::dds
