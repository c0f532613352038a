// Whether an osprey reader is exposed to the open Cyclone DDS 0.10.2 finding of the dds_sample
// fuzz target (fuzz/README.md, "Open findings"): its XCDR2 check of 8-byte values counts 4 bytes a
// value, so it accepts a sample shorter than its content. The reader's type (its sertype) is the one
// Cyclone's receive path deserializes a network sample with (ddsi_serdata_from_ser); these tests
// hand it bytes the way that path does, through ddsi_serdata_from_ser_iov, in one process.
//
// Every XCDR2 sample here is little-endian, as the host: Cyclone byte-swaps nothing, so the defect
// only reads past the short buffer and never writes (a big-endian one would write past it).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../dds/dds_test_support.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/messages/imu.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;

constexpr std::array<unsigned char, 4> kCdrLe = {0x00, 0x01, 0x00, 0x00};   // XCDR1, little-endian
constexpr std::array<unsigned char, 4> kCdr2Le = {0x00, 0x07, 0x00, 0x00};  // XCDR2, little-endian
// An Imu is 56 bytes in either encoding: its 8-byte values are 8-aligned in XCDR1 and, all
// following each other from offset 0, in XCDR2 too.
constexpr std::size_t kImuBytes = 56;

/// The type a reader deserializes received samples with: that of a sample it took (one written
/// in this process, with the reader's data representation).
class ReceivedType {
 public:
  explicit ReceivedType(dds_entity_t reader) {
    dds_sample_info_t info;
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (dds_takecdr(reader, &sample_, 1, &info, 0) <= 0) {
      if (std::chrono::steady_clock::now() > until) throw std::runtime_error("the reader got no sample");
      std::this_thread::sleep_for(10ms);
    }
  }
  ~ReceivedType() { ddsi_serdata_unref(sample_); }
  ReceivedType(const ReceivedType&) = delete;
  ReceivedType& operator=(const ReceivedType&) = delete;

  /// Whether Cyclone makes a sample of `payload_bytes` zero bytes after `header` (what it does
  /// with a received one before the reader sees it).
  bool accepts(const std::array<unsigned char, 4>& header, std::size_t payload_bytes) const {
    std::vector<unsigned char> bytes(header.size() + payload_bytes, 0);
    std::memcpy(bytes.data(), header.data(), header.size());
    ddsrt_iovec_t iov;
    iov.iov_base = bytes.data();
    iov.iov_len = static_cast<decltype(iov.iov_len)>(bytes.size());
    ddsi_serdata* d = ddsi_serdata_from_ser_iov(sample_->type, SDK_DATA, 1, &iov, bytes.size());
    if (d == nullptr) return false;
    ddsi_serdata_unref(d);
    return true;
  }

 private:
  ddsi_serdata* sample_ = nullptr;
};

void write_one_imu(dds::MessageWriter& writer) {
  msg::Imu imu;
  imu.stamp = 1;
  writer.write(&imu);
}

TEST(DdsXcdr2Defect, OspreysReaderRefusesAShortXcdr1SampleButAcceptsAShortXcdr2One) {
  const dds::Participant participant(test::kDomainXcdr);
  const std::string topic = test::unique_topic("imu");
  const dds::QosSpec qos;
  dds::MessageWriter writer(participant, topic, msg::Imu::kTypeName, qos);
  const dds::MessageReader reader(participant, topic, msg::Imu::kTypeName, qos);
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 5s));
  write_one_imu(writer);
  const ReceivedType type(reader.reader().handle());
  EXPECT_TRUE(type.accepts(kCdrLe, kImuBytes));
  EXPECT_FALSE(type.accepts(kCdrLe, kImuBytes - 4));  // XCDR1 is checked right
  EXPECT_TRUE(type.accepts(kCdr2Le, kImuBytes));      // osprey's readers take XCDR2 as well
  // The defect. When this fails, Cyclone checks XCDR2 right: close the open finding (fuzz/README.md),
  // and let `osprey-dev fuzz-smoke` run dds_sample again.
  EXPECT_TRUE(type.accepts(kCdr2Le, kImuBytes - 4)) << "Cyclone now refuses a short XCDR2 sample";
}

TEST(DdsXcdr2Defect, AReaderRestrictedToXcdr1StillAcceptsAShortXcdr2Sample) {
  // A reader whose data representation QoS is XCDR1 only matches XCDR1 writers, but Cyclone
  // 0.10.2 deserializes a sample by the encapsulation its header names: restricting osprey to
  // XCDR1 would not keep such a sample (from a writer that announces XCDR1) away from normalize.
  const dds::Participant participant(test::kDomainXcdr);
  const dds::Topic topic(participant, dds::find_codec(msg::Imu::kTypeName)->descriptor(), test::unique_topic("imu1"));
  const dds::Qos qos{dds::QosSpec{}};
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos.get(), 1, &xcdr1);
  const dds::Writer writer(participant, topic, qos);
  const dds::Reader reader(participant, topic, qos);
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  const msg::Imu imu;
  dds::find_codec(msg::Imu::kTypeName)->with_sample(&imu, [&](const void* sample) { writer.write(sample); });
  const ReceivedType type(reader.handle());
  EXPECT_TRUE(type.accepts(kCdrLe, kImuBytes));
  EXPECT_FALSE(type.accepts(kCdrLe, kImuBytes - 4));
  EXPECT_TRUE(type.accepts(kCdr2Le, kImuBytes - 4)) << "an XCDR1-only reader now refuses XCDR2";
}

}  // namespace
}  // namespace osprey
