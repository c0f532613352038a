#include "bridge_set.hpp"

#include <chrono>
#include <thread>

#include "osprey/dds/error.hpp"

namespace osprey::dds {

struct BridgeSet::Outgoing final : OutputTap {
  std::unique_ptr<MessageWriter> writer;
  std::atomic<std::uint64_t> written{0};
  std::atomic<std::uint64_t> failures{0};
  std::function<void(const std::string&)> warn;

  void on_message(const OutputBase&, const std::shared_ptr<const void>& message) override {
    try {
      writer->write(message.get());
      ++written;
    } catch (const std::exception& e) {
      // A reliable writer gives up after its blocking time when readers do not acknowledge:
      // counted, reported once, and the run goes on (the next message replaces this one).
      if (failures++ == 0) warn("DDS write on '" + writer->topic().name() + "' failed: " + e.what());
    }
  }
};

struct BridgeSet::Incoming {
  std::unique_ptr<MessageReader> reader;
  std::atomic<std::uint64_t> received{0};
};

BridgeSet::BridgeSet(std::uint32_t domain, const NetworkConfig& config, std::function<void(const std::string&)> warn,
                     std::function<void(const std::string&)> fail)
    : participant_(domain, config), warn_(std::move(warn)) {
  fail_ = [this, fail = std::move(fail)](const std::string& e) {
    failed_.store(true);
    fail(e);
  };
}

BridgeSet::~BridgeSet() {
  if (failed_.load()) std::this_thread::sleep_for(std::chrono::duration<double>(kFailureLingerS));
  // Readers first: their listeners deliver into inputs that the runtime clears next.
  link_.reset();
  incoming_.clear();
  outgoing_.clear();
}

void BridgeSet::add_output(const Bridge& bridge, OutputBase& output) {
  auto it = outgoing_.find(bridge.topic);
  if (it == outgoing_.end()) {
    auto out = std::make_unique<Outgoing>();
    out->warn = warn_;
    out->writer =
        std::make_unique<MessageWriter>(participant_, bridge.topic, bridge.type, bridge.connection.qos, fail_);
    output.add_tap(*out);
    it = outgoing_.emplace(bridge.topic, std::move(out)).first;
  }
}

void BridgeSet::add_input(const Bridge& bridge, InputBase& input) {
  auto in = std::make_unique<Incoming>();
  Incoming* raw = in.get();
  input.set_depth(bridge.connection.depth);
  input.mark_connected();
  in->reader = std::make_unique<MessageReader>(participant_, bridge.topic, bridge.type, bridge.connection.qos, fail_,
                                               [raw, &input](std::shared_ptr<const void> m) {
                                                 input.deliver(std::move(m));
                                                 ++raw->received;
                                               });
  incoming_.push_back(std::move(in));
}

LinkMonitor& BridgeSet::add_link_monitor(LinkMonitor::Options options, LinkMonitor::Log info) {
  link_ = std::make_unique<LinkMonitor>(participant_, std::move(options), std::move(info), warn_);
  return *link_;
}

std::vector<std::string> BridgeSet::unmatched_outputs() const {
  std::vector<std::string> topics;
  for (const auto& [topic, out] : outgoing_)
    if (out->writer->writer().matched_readers() == 0) topics.push_back(topic);
  return topics;
}

Value BridgeSet::report() const {
  Value r = Value::make_map();
  if (link_) r.set("link", link_->report());
  for (const auto& [topic, out] : outgoing_) {
    Value e = Value::make_map();
    e.set("written", Value::from_int(static_cast<std::int64_t>(out->written.load())));
    e.set("write_failures", Value::from_int(static_cast<std::int64_t>(out->failures.load())));
    r.set(topic, std::move(e));
  }
  for (const auto& in : incoming_) {
    Value e = Value::make_map();
    e.set("received", Value::from_int(static_cast<std::int64_t>(in->received.load())));
    e.set("rejected", Value::from_int(static_cast<std::int64_t>(in->reader->rejected())));
    // Refused before Cyclone read them (guarded_sertype.hpp): per type, over the process.
    const std::string dds_type = dds_type_name(in->reader->codec().type_name());
    e.set("refused", Value::from_int(static_cast<std::int64_t>(refused_samples(dds_type).count)));
    r.set(in->reader->topic().name(), std::move(e));
  }
  return r;
}

}  // namespace osprey::dds
