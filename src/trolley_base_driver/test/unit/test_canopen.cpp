#include <gtest/gtest.h>

#include "trolley_base_driver/canopen.h"
#include "trolley_base_driver/drive_emulator.h"

using namespace trolley;
using namespace trolley::canopen;

TEST(Nmt, Frames)
{
  EXPECT_EQ(can::toCandump(makeNmt(NmtCommand::kStart, 1)), "000#0101");
  EXPECT_EQ(can::toCandump(makeNmt(NmtCommand::kPreOperational, 2)), "000#8002");
  EXPECT_EQ(can::toCandump(makeNmt(NmtCommand::kResetNode, 0)), "000#8100");
  EXPECT_EQ(can::toCandump(makeSync()), "080#");
  EXPECT_EQ(can::toCandump(makeHeartbeat(3, NmtState::kOperational)), "703#05");
}

TEST(Sdo, ExpeditedRequestEncoding)
{
  SdoRequest r;
  r.index = 0x6060;
  r.size = 1;
  r.value = 3;
  EXPECT_EQ(can::toCandump(encodeSdoRequest(1, r)), "601#2F60600003000000");
  r.index = 0x1017;
  r.size = 2;
  r.value = 100;
  EXPECT_EQ(can::toCandump(encodeSdoRequest(1, r)), "601#2B17100064000000");
  r.index = 0x6083;
  r.size = 4;
  r.value = 0x12345678;
  EXPECT_EQ(can::toCandump(encodeSdoRequest(2, r)), "602#2383600078563412");
  r.write = false;
  r.index = 0x1000;
  EXPECT_EQ(can::toCandump(encodeSdoRequest(1, r)), "601#4000100000000000");
}

TEST(Sdo, ResponseDecoding)
{
  can::Frame f;
  ASSERT_TRUE(can::parseCandump("581#4B41600037020000", f));
  SdoMessage m = decodeSdo(f, true);
  EXPECT_EQ(m.kind, SdoMessage::Kind::kUploadResponse);
  EXPECT_EQ(m.index, 0x6041);
  EXPECT_EQ(m.size, 2);
  EXPECT_EQ(m.value, 0x0237u);
  ASSERT_TRUE(can::parseCandump("581#8060600030000906", f));
  m = decodeSdo(f, true);
  EXPECT_EQ(m.kind, SdoMessage::Kind::kAbort);
  EXPECT_EQ(m.value, 0x06090030u);
  ASSERT_TRUE(can::parseCandump("581#41001000", f));  // short frame
  EXPECT_EQ(decodeSdo(f, true).kind, SdoMessage::Kind::kUnsupported);
  ASSERT_TRUE(can::parseCandump("581#4100100004000000", f));  // segmented upload: unsupported
  EXPECT_EQ(decodeSdo(f, true).kind, SdoMessage::Kind::kUnsupported);
}

TEST(Sdo, AbortTextIsReadable)
{
  EXPECT_EQ(describeSdoAbort(0x06020000), "0x06020000 object does not exist in the object dictionary");
  EXPECT_NE(describeSdoAbort(0x12345678).find("unknown"), std::string::npos);
}

TEST(SdoClient, SequenceTimeoutRetryAndFailure)
{
  SdoClient c(1, 0.1, 1);
  SdoRequest a, b;
  a.index = 0x6060;
  a.size = 1;
  a.value = 3;
  a.label = "mode";
  b.index = 0x6083;
  b.value = 1000;
  b.label = "accel";
  c.start({ a, b });
  std::vector<can::Frame> tx;
  c.update(0.0, tx);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_EQ(can::toCandump(tx[0]), "601#2F60600003000000");
  tx.clear();
  c.update(0.05, tx);
  EXPECT_TRUE(tx.empty()) << "one transfer at a time";
  can::Frame ok;
  ASSERT_TRUE(can::parseCandump("581#6060600000000000", ok));
  EXPECT_TRUE(c.handle(ok));
  c.update(0.06, tx);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_EQ(can::toCandump(tx[0]), "601#23836000E8030000");
  tx.clear();
  c.update(0.17, tx);  // timeout -> retry (1 retry allowed)
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_EQ(can::toCandump(tx[0]), "601#23836000E8030000");
  tx.clear();
  c.update(0.28, tx);  // second timeout -> failed, abort sent
  EXPECT_EQ(c.status(), SdoClient::Status::kFailed);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_EQ(can::toCandump(tx[0]), "601#8083600000000405");
  EXPECT_NE(c.error().find("timed out"), std::string::npos);
  EXPECT_NE(c.error().find("accel"), std::string::npos);
}

TEST(SdoClient, AbortFromServerNamesTheCode)
{
  // against the emulated drive: mode 1 (profile position) is not supported
  base_driver::EmulatedDrive drive{ base_driver::EmulatedDriveParams{} };
  std::vector<can::Frame> bus;
  drive.powerOn(0.0, bus);
  bus.clear();
  SdoClient c(1);
  SdoRequest r;
  r.index = 0x6060;
  r.size = 1;
  r.value = 1;
  r.label = "mode of operation";
  c.start({ r });
  std::vector<can::Frame> tx;
  c.update(0.0, tx);
  ASSERT_EQ(tx.size(), 1u);
  drive.handle(tx[0], 0.0, bus);
  ASSERT_EQ(bus.size(), 1u);
  EXPECT_EQ(can::toCandump(bus[0]), "581#8060600030000906");
  EXPECT_TRUE(c.handle(bus[0]));
  EXPECT_EQ(c.status(), SdoClient::Status::kFailed);
  EXPECT_NE(c.error().find("0x06090030"), std::string::npos);
  EXPECT_NE(c.error().find("mode of operation"), std::string::npos);
}

TEST(SdoClient, UploadChecksExpectedValue)
{
  SdoClient c(2);
  SdoRequest r;
  r.write = false;
  r.index = 0x1000;
  r.expect_mask = 0xFFFF;
  r.expected = 402;
  c.start({ r });
  std::vector<can::Frame> tx;
  c.update(0.0, tx);
  can::Frame f;
  ASSERT_TRUE(can::parseCandump("582#4300100091010200", f));  // 0x191 = 401: I/O module
  EXPECT_TRUE(c.handle(f));
  EXPECT_EQ(c.status(), SdoClient::Status::kFailed);
  EXPECT_NE(c.error().find("expected"), std::string::npos);
}

TEST(Emcy, DecodeAndDescribe)
{
  can::Frame f;
  ASSERT_TRUE(can::parseCandump("081#1023010000000000", f));
  uint8_t node = 0;
  Emcy e;
  ASSERT_TRUE(decodeEmcy(f, node, e));
  EXPECT_EQ(node, 1);
  EXPECT_EQ(e.code, 0x2310);
  EXPECT_EQ(e.describe(), "0x2310 continuous over-current (motor side); register 0x01");
  EXPECT_EQ(describeEmcyCode(0x2399), "0x2399 current error");
  EXPECT_EQ(describeEmcyCode(0xFF42), "0xFF42 device specific error");
  EXPECT_EQ(describeEmcyCode(0x0000), "0x0000 error reset / no error");
  ASSERT_TRUE(can::parseCandump("080#", f));  // SYNC is not an EMCY
  EXPECT_FALSE(decodeEmcy(f, node, e));
  ASSERT_TRUE(can::parseCandump("081#1023", f));  // short
  EXPECT_FALSE(decodeEmcy(f, node, e));
  EXPECT_EQ(can::toCandump(encodeEmcy(1, { 0x2310, 0x01, {} })), "081#1023010000000000");
}

TEST(Heartbeat, ConsumerTracksStateBootAndLoss)
{
  HeartbeatConsumer hb(1, 0.3);
  can::Frame f;
  EXPECT_FALSE(hb.lost(10.0)) << "never heard: not 'lost' (configuration reports that)";
  ASSERT_TRUE(can::parseCandump("701#00", f));
  EXPECT_TRUE(hb.handle(f, 1.0));
  EXPECT_TRUE(hb.takeBootUp());
  EXPECT_FALSE(hb.takeBootUp());
  ASSERT_TRUE(can::parseCandump("701#05", f));
  EXPECT_TRUE(hb.handle(f, 1.1));
  EXPECT_EQ(hb.state(), NmtState::kOperational);
  EXPECT_FALSE(hb.lost(1.4));
  EXPECT_TRUE(hb.lost(1.41));
  ASSERT_TRUE(can::parseCandump("702#05", f));
  EXPECT_FALSE(hb.handle(f, 1.5)) << "other node";
  ASSERT_TRUE(can::parseCandump("701#33", f));
  EXPECT_TRUE(hb.handle(f, 1.5));
  EXPECT_TRUE(hb.lost(1.5)) << "a malformed state does not refresh the consumer";
}
