#include <gtest/gtest.h>

#include "trolley_base_driver/can_frame.h"

using trolley::can::Frame;

TEST(CanFrame, CandumpRoundTrip)
{
  for (const char* s :
       { "601#2F60600003000000", "000#8001", "080#", "123#R", "123#R3", "18FF1234#DEADBEEF", "7FF#0102030405060708" })
  {
    Frame f;
    std::string err;
    ASSERT_TRUE(trolley::can::parseCandump(s, f, &err)) << s << ": " << err;
    EXPECT_EQ(trolley::can::toCandump(f), s);
  }
  Frame f;
  ASSERT_TRUE(trolley::can::parseCandump("18FF1234#DEADBEEF", f));
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x18FF1234u);
  EXPECT_EQ(f.dlc, 4);
  EXPECT_EQ(f.data[0], 0xDE);
}

TEST(CanFrame, CandumpRejectsMalformed)
{
  Frame f;
  std::string err;
  for (const char* s :
       { "", "601", "6010#00", "60G#00", "800#00", "601#0", "601#0G", "601#000102030405060708", "123#R9", "123#Rx" })
  {
    EXPECT_FALSE(trolley::can::parseCandump(s, f, &err)) << s;
    EXPECT_FALSE(err.empty());
  }
}

TEST(CanFrame, ErrorFrameBusOff)
{
  Frame f;
  ASSERT_TRUE(trolley::can::parseCandump("20000040#0000000000000000", f));
  EXPECT_TRUE(f.error);
  EXPECT_TRUE(f.isBusOff());
  EXPECT_EQ(trolley::can::toCandump(f), "20000040#0000000000000000");
}

TEST(GatewayFrame, EncodeMatchesWireLayout)
{
  Frame f(0x601, { 0x2F, 0x60, 0x60, 0x00, 0x03 });
  uint8_t b[13];
  trolley::can::encodeGatewayFrame(f, b);
  const uint8_t expected[13] = { 0x05, 0, 0, 0x06, 0x01, 0x2F, 0x60, 0x60, 0x00, 0x03, 0, 0, 0 };
  for (int i = 0; i < 13; ++i)
    EXPECT_EQ(b[i], expected[i]) << "byte " << i;
  Frame e;
  e.id = 0x18FF1234;
  e.extended = true;
  e.rtr = true;
  e.dlc = 2;
  trolley::can::encodeGatewayFrame(e, b);
  EXPECT_EQ(b[0], 0xC2);
  EXPECT_EQ(b[1], 0x18);
  EXPECT_EQ(b[4], 0x34);
  Frame d;
  ASSERT_TRUE(trolley::can::decodeGatewayFrame(b, 13, d));
  EXPECT_EQ(d, e);
}

TEST(GatewayFrame, DecodeRejectsInvalid)
{
  uint8_t b[13] = { 0x09, 0, 0, 0x01, 0x23, 0, 0, 0, 0, 0, 0, 0, 0 };
  Frame f;
  std::string err;
  EXPECT_FALSE(trolley::can::decodeGatewayFrame(b, 13, f, &err));  // dlc 9
  EXPECT_NE(err.find("DLC"), std::string::npos);
  b[0] = 0x08;
  b[3] = 0x08;  // standard id 0x823 > 0x7FF
  EXPECT_FALSE(trolley::can::decodeGatewayFrame(b, 13, f, &err));
  b[3] = 0x01;
  EXPECT_TRUE(trolley::can::decodeGatewayFrame(b, 13, f, &err));
  EXPECT_FALSE(trolley::can::decodeGatewayFrame(b, 12, f, &err));
  b[0] = 0x18;  // reserved bit
  EXPECT_FALSE(trolley::can::decodeGatewayFrame(b, 13, f, &err));
  EXPECT_FALSE(trolley::can::decodeGatewayFrame(nullptr, 13, f, &err));
}

TEST(GatewayFrame, DatagramWithSeveralFrames)
{
  std::vector<uint8_t> dg(39);
  trolley::can::encodeGatewayFrame(Frame(0x701, { 0x05 }), &dg[0]);
  trolley::can::encodeGatewayFrame(Frame(0x181, { 0x37, 0x02 }), &dg[13]);
  trolley::can::encodeGatewayFrame(Frame(0x080, {}), &dg[26]);
  std::vector<Frame> out;
  ASSERT_TRUE(trolley::can::decodeGatewayDatagram(dg.data(), dg.size(), out));
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(trolley::can::toCandump(out[1]), "181#3702");
  out.clear();
  std::string err;
  EXPECT_FALSE(trolley::can::decodeGatewayDatagram(dg.data(), 20, out, &err));
  EXPECT_FALSE(trolley::can::decodeGatewayDatagram(dg.data(), 0, out, &err));
}

TEST(CanFrame, LittleEndianHelpers)
{
  uint8_t b[4];
  trolley::can::putU32(b, 0x12345678u);
  EXPECT_EQ(b[0], 0x78);
  EXPECT_EQ(trolley::can::getU32(b), 0x12345678u);
  trolley::can::putU16(b, 0xBEEF);
  EXPECT_EQ(trolley::can::getU16(b), 0xBEEF);
}
