// Ports: zero-copy delivery, queue depth, latest value, taps.
#include <gtest/gtest.h>

#include "osprey/messages/vector.hpp"
#include "osprey/port.hpp"

namespace osprey {
namespace {

struct Owner : PortOwner {};

TEST(Ports, DeliveryIsZeroCopy) {
  Owner a, b, c;
  OutputPort<msg::Vector> out(a, "out");
  InputPort<msg::Vector> in1(b, "in");
  InputPort<msg::Vector> in2(c, "in");
  out.connect(in1);
  out.connect(in2);
  auto m = std::make_shared<const msg::Vector>(msg::Vector{5, {1.0, 2.0}});
  out.publish(m);
  // Both readers share the writer's object: no copy was made.
  EXPECT_EQ(in1.latest().get(), m.get());
  EXPECT_EQ(in2.take().get(), m.get());
  EXPECT_EQ(out.published(), 1u);
  EXPECT_TRUE(in1.connected());
}

TEST(Ports, QueueKeepsTheNewestDepthMessagesAndCountsDrops) {
  Owner a, b;
  OutputPort<msg::Scalar> out(a, "out");
  InputPort<msg::Scalar> in(b, "in");
  in.set_depth(3);
  out.connect(in);
  for (int i = 0; i < 5; ++i) out.publish(msg::Scalar{i, static_cast<double>(i)});
  EXPECT_EQ(in.unread(), 3u);
  EXPECT_EQ(in.dropped(), 2u);
  EXPECT_EQ(in.received(), 5u);
  EXPECT_EQ(in.take()->value, 2.0);
  EXPECT_EQ(in.take()->value, 3.0);
  EXPECT_EQ(in.latest()->value, 4.0);  // latest does not consume
  EXPECT_EQ(in.take()->value, 4.0);
  EXPECT_EQ(in.take(), nullptr);
  EXPECT_EQ(in.latest()->value, 4.0);
  in.clear();
  EXPECT_EQ(in.latest(), nullptr);
}

TEST(Ports, TapsSeeEveryMessage) {
  struct Counter : OutputTap {
    int n = 0;
    void on_message(const OutputBase& port, const std::shared_ptr<const void>&) override {
      EXPECT_EQ(port.name(), "out");
      ++n;
    }
  } tap;
  Owner a;
  OutputPort<msg::Scalar> out(a, "out");
  out.add_tap(tap);
  out.publish(msg::Scalar{});
  out.publish(msg::Scalar{});
  EXPECT_EQ(tap.n, 2);
}

TEST(Ports, OwnersListTheirPortsInDeclarationOrder) {
  Owner a;
  InputPort<msg::Scalar> x(a, "x");
  OutputPort<msg::Vector> y(a, "y");
  ASSERT_EQ(a.ports().size(), 2u);
  EXPECT_EQ(a.find_port("y"), &y);
  EXPECT_EQ(a.find_port("z"), nullptr);
  EXPECT_EQ(x.type().name, "osprey.msg.Scalar");
  EXPECT_EQ(y.direction(), PortDirection::Output);
}

TEST(Messages, CsvHeaderAndRowFollowTheFieldList) {
  const msg::Vector v{7, {0.1, -2.5, 1e300}};
  std::string header, row;
  const MessageTypeInfo& info = message_type<msg::Vector>();
  info.csv_header(&v, header);
  info.csv_row(&v, row);
  EXPECT_EQ(header, ",data.0,data.1,data.2");
  EXPECT_EQ(row, ",0.1,-2.5,1e+300");
  EXPECT_EQ(info.stamp(&v), 7);
}

}  // namespace
}  // namespace osprey
