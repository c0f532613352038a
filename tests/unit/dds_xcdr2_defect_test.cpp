// osprey's readers refuse the samples of the Cyclone DDS 0.10.2 XCDR2 finding (fuzz/README.md,
// "Fixed findings"): Cyclone checks an XCDR2 8-byte value against 4 bytes, so it accepts a sample
// shorter than its content and reads (for a big-endian one: writes) past it. osprey's sertype
// (framework/src/dds/guarded_sertype.hpp) refuses, before Cyclone normalizes it, every received
// sample that is not XCDR1 or whose length does not fit the type, and counts it.
//
// The reader's type (its sertype) is the one Cyclone's receive path deserializes a network sample
// with (ddsi_serdata_from_ser); these tests hand it bytes the way that path does, through
// ddsi_serdata_from_ser_iov, and through Cyclone's local delivery from a writer of Cyclone's own
// type, which hands the serialized sample to the reader's type the same way.
//
// Every XCDR2 sample here is little-endian, as the host: even unchecked, Cyclone would byte-swap
// nothing, so the defect could only read past the short buffer, never write.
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
#include "osprey/dds/codec.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/messages/imu.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;

using Header = std::array<unsigned char, 4>;
constexpr Header kCdrLe = {0x00, 0x01, 0x00, 0x00};   // XCDR1, little-endian
constexpr Header kCdrBe = {0x00, 0x00, 0x00, 0x00};   // XCDR1, big-endian
constexpr Header kCdr2Le = {0x00, 0x07, 0x00, 0x00};  // XCDR2, little-endian
constexpr Header kCdr2Be = {0x00, 0x06, 0x00, 0x00};  // XCDR2, big-endian
constexpr Header kPlCdr2Le = {0x00, 0x0b, 0x00, 0x00};
// An Imu is 56 bytes in either encoding: its 8-byte values are 8-aligned in XCDR1 and, all
// following each other from offset 0, in XCDR2 too.
constexpr std::size_t kImuBytes = 56;
const std::string kImuDdsType = "osprey::msg::Imu";

std::vector<unsigned char> sample_bytes(const Header& header, std::size_t payload_bytes) {
  std::vector<unsigned char> bytes(header.size() + payload_bytes, 0);
  std::memcpy(bytes.data(), header.data(), header.size());
  return bytes;
}

/// Whether `type` makes a sample of these bytes (what Cyclone does with a received one before
/// any reader sees it).
bool accepts(const ddsi_sertype* type, std::vector<unsigned char> bytes) {
  ddsrt_iovec_t iov;
  iov.iov_base = bytes.data();
  iov.iov_len = static_cast<decltype(iov.iov_len)>(bytes.size());
  ddsi_serdata* d = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, bytes.size());
  if (d == nullptr) return false;
  ddsi_serdata_unref(d);
  return true;
}

/// A sample a reader took, serialized (dds_takecdr): its type is the reader's.
class TakenSample {
 public:
  explicit TakenSample(dds_entity_t reader) {
    dds_sample_info_t info;
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (dds_takecdr(reader, &sample_, 1, &info, 0) <= 0) {
      if (std::chrono::steady_clock::now() > until) throw std::runtime_error("the reader got no sample");
      std::this_thread::sleep_for(10ms);
    }
  }
  ~TakenSample() { ddsi_serdata_unref(sample_); }
  TakenSample(const TakenSample&) = delete;
  TakenSample& operator=(const TakenSample&) = delete;
  const ddsi_serdata* get() const { return sample_; }

 private:
  ddsi_serdata* sample_ = nullptr;
};

void write_one_imu(const dds::MessageWriter& writer) {
  msg::Imu imu;
  imu.stamp = 1;
  writer.write(&imu);
}

std::uint64_t refused_imus() { return dds::refused_samples(kImuDdsType).count; }

TEST(DdsXcdr2Defect, OspreysReaderRefusesXcdr2AndLengthsThatDoNotFitTheTypeAndCountsThem) {
  const dds::Participant participant(test::kDomainXcdr);
  const std::string topic = test::unique_topic("imu");
  const dds::QosSpec qos;
  const dds::MessageWriter writer(participant, topic, msg::Imu::kTypeName, qos);
  const dds::MessageReader reader(participant, topic, msg::Imu::kTypeName, qos);
  ASSERT_TRUE(writer.writer().wait_for_readers(1, 5s));
  write_one_imu(writer);
  const TakenSample taken(reader.reader().handle());
  const ddsi_sertype* type = taken.get()->type;

  // What osprey's writer wrote: XCDR1, 56 bytes.
  std::vector<unsigned char> written(ddsi_serdata_size(taken.get()));
  ddsi_serdata_to_ser(taken.get(), 0, written.size(), written.data());
  ASSERT_EQ(written.size(), 4 + kImuBytes);
  EXPECT_EQ(written[0], 0x00);
  EXPECT_EQ(written[1], DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN ? 0x01 : 0x00) << "osprey writes XCDR1 in native order";
  EXPECT_TRUE(accepts(type, written));

  const std::uint64_t before = refused_imus();
  EXPECT_TRUE(accepts(type, sample_bytes(kCdrLe, kImuBytes)));
  EXPECT_TRUE(accepts(type, sample_bytes(kCdrBe, kImuBytes)));
  EXPECT_TRUE(accepts(type, sample_bytes(kCdrLe, kImuBytes + 3)));  // padding to a multiple of 4
  EXPECT_EQ(refused_imus(), before);

  // The finding: an XCDR2 Imu 4 bytes short, which Cyclone 0.10.2 alone accepts.
  EXPECT_FALSE(accepts(type, sample_bytes(kCdr2Le, kImuBytes - 4)));
  EXPECT_EQ(refused_imus(), before + 1);
  EXPECT_NE(dds::refused_samples(kImuDdsType).last_reason.find("0x0007 (XCDR2) is not XCDR1"), std::string::npos)
      << dds::refused_samples(kImuDdsType).last_reason;
  // Every other XCDR2 encoding too, well-formed or not.
  EXPECT_FALSE(accepts(type, sample_bytes(kCdr2Le, kImuBytes)));
  EXPECT_FALSE(accepts(type, sample_bytes(kCdr2Be, kImuBytes - 4)));
  EXPECT_FALSE(accepts(type, sample_bytes(kPlCdr2Le, kImuBytes)));
  // Lengths that do not fit the type, in XCDR1.
  EXPECT_FALSE(accepts(type, sample_bytes(kCdrLe, kImuBytes - 4)));
  EXPECT_NE(dds::refused_samples(kImuDdsType).last_reason.find("52 bytes of XCDR1 data, where the type needs 56 to 59"),
            std::string::npos)
      << dds::refused_samples(kImuDdsType).last_reason;
  EXPECT_FALSE(accepts(type, sample_bytes(kCdrLe, kImuBytes + 8)));
  EXPECT_FALSE(accepts(type, std::vector<unsigned char>{0x00, 0x01}));  // shorter than the header
  EXPECT_EQ(refused_imus(), before + 7);
  EXPECT_GE(dds::refused_samples_total(), refused_imus());
}

TEST(DdsXcdr2Defect, EveryOspreyTopicHasTheCheckedSertype) {
  // The topic's own sertype, and the writer's and reader's copies of it (one per data
  // representation), all refuse the short XCDR2 sample.
  const dds::Participant participant(test::kDomainXcdr);
  const std::string name = test::unique_topic("imu_topic");
  const dds::Topic topic(participant, dds::find_codec(msg::Imu::kTypeName)->descriptor(), name);
  ASSERT_NE(topic.sertype(), nullptr);
  EXPECT_TRUE(accepts(topic.sertype(), sample_bytes(kCdrLe, kImuBytes)));
  EXPECT_FALSE(accepts(topic.sertype(), sample_bytes(kCdr2Le, kImuBytes - 4)));
  // Two topics of one type in a domain share it (Cyclone interns equal sertypes).
  const dds::Topic again(participant, dds::find_codec(msg::Imu::kTypeName)->descriptor(), test::unique_topic("imu2"));
  EXPECT_EQ(again.sertype(), topic.sertype());
  // Every osprey type can have it (each is XCDR1-capable).
  for (const std::string& type : dds::codec_type_names()) {
    const dds::Topic t(participant, dds::find_codec(type)->descriptor(), test::unique_topic(type));
    EXPECT_FALSE(accepts(t.sertype(), sample_bytes(kCdr2Le, 0))) << type;
  }
}

// A peer that writes with Cyclone's own type (a plain dds_create_topic, no osprey), which lets it
// make the short XCDR2 sample: Cyclone's delivery hands the sample's bytes to the osprey reader's
// type, as the network receive path does.
TEST(DdsXcdr2Defect, AHostileWriterOfCyclonesOwnTypeReachesNoOspreyReader) {
  const dds::Participant participant(test::kDomainXcdr);
  const std::string name = test::unique_topic("imu_hostile");
  const dds_topic_descriptor_t& desc = dds::find_codec(msg::Imu::kTypeName)->descriptor();
  // The hostile side: Cyclone's plain topic, writer and reader (no osprey), in this participant.
  const dds_entity_t plain_topic = dds_create_topic(participant.handle(), &desc, name.c_str(), nullptr, nullptr);
  ASSERT_GT(plain_topic, 0);
  const dds::Qos reliable{dds::QosSpec{}};
  const dds_entity_t plain_writer = dds_create_writer(participant.handle(), plain_topic, reliable.get(), nullptr);
  const dds_entity_t plain_reader = dds_create_reader(participant.handle(), plain_topic, reliable.get(), nullptr);
  ASSERT_GT(plain_writer, 0);
  ASSERT_GT(plain_reader, 0);
  // osprey's reader of the topic.
  dds::MessageReader reader(participant, name, msg::Imu::kTypeName, dds::QosSpec{});
  ASSERT_TRUE(reader.reader().wait_for_writers(1, 5s));
  std::vector<std::shared_ptr<const void>> got;
  const auto take_all = [&] { reader.take([&](std::shared_ptr<const void> m) { got.push_back(std::move(m)); }); };
  const auto wait_for = [&](std::size_t n) {
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (got.size() < n && std::chrono::steady_clock::now() < until) {
      reader.wait(100ms);
      take_all();
    }
  };

  // A valid sample from the plain writer arrives, decoded.
  std::vector<char> zero(desc.m_size, 0);
  ASSERT_EQ(dds_write(plain_writer, zero.data()), DDS_RETCODE_OK);
  wait_for(1);
  ASSERT_EQ(got.size(), 1u);
  const TakenSample plain(plain_reader);  // Cyclone's own type, unchecked
  const ddsi_sertype* cyclone_type = plain.get()->type;
  ASSERT_TRUE(accepts(cyclone_type, sample_bytes(kCdr2Le, kImuBytes - 4))) << "Cyclone now checks XCDR2 right";

  // The short XCDR2 sample, made by Cyclone's own (unchecked) type and written as such: the
  // reader's type gets its serialized bytes, refuses and counts it, and the reader sees nothing.
  const std::uint64_t before = refused_imus();
  std::vector<unsigned char> hostile = sample_bytes(kCdr2Le, kImuBytes - 4);
  ddsrt_iovec_t iov;
  iov.iov_base = hostile.data();
  iov.iov_len = static_cast<decltype(iov.iov_len)>(hostile.size());
  ddsi_serdata* d = ddsi_serdata_from_ser_iov(cyclone_type, SDK_DATA, 1, &iov, hostile.size());
  ASSERT_NE(d, nullptr);
  ASSERT_EQ(dds_writecdr(plain_writer, d), DDS_RETCODE_OK);  // takes the reference
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (refused_imus() == before && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(refused_imus(), before + 1);
  // And a valid one after it still arrives (and only it).
  ASSERT_EQ(dds_write(plain_writer, zero.data()), DDS_RETCODE_OK);
  wait_for(2);
  EXPECT_EQ(got.size(), 2u);
  EXPECT_EQ(reader.rejected(), 0u);
  dds_delete(plain_reader);
  dds_delete(plain_writer);
  dds_delete(plain_topic);
}

}  // namespace
}  // namespace osprey
