#include "common/tb/tb_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/tb/event_file_check.h"
#include "idl/tb_event.pb.h"

namespace camrl::tb {
namespace {

namespace fs = std::filesystem;

std::uint64_t Le(const std::string& s, std::size_t pos, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint64_t{static_cast<unsigned char>(s[pos + i])} << (8 * i);
  return v;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class TbWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("camrl_tb_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST(Crc32cTest, MatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(Crc32c("", 0), 0u);
}

TEST(Crc32cTest, MaskRotatesAndAddsTheConstant) {
  EXPECT_EQ(MaskCrc(0), 0xa282ead8u);
  EXPECT_EQ(MaskCrc(0x8000u), 1u + 0xa282ead8u);
}

TEST_F(TbWriterTest, WritesFramedEventsWithValidChecksumsAndScalars) {
  std::string path;
  {
    auto w = TbWriter::Open(dir_);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    path = w->path();
    EXPECT_EQ(fs::path(path).filename().string().rfind("events.out.tfevents.", 0), 0u);
    ASSERT_TRUE(w->Write(100, {{"loss", 0.5}, {"mean_q", 1.25}}).ok());
    ASSERT_TRUE(w->Write(200, {{"loss", 0.25}, {"eval/a", -3.0}}).ok());
  }
  const std::string bytes = ReadAll(path);
  // Walk the framing by hand: length, masked CRC of the length, data, masked CRC of data.
  std::vector<std::string> records;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    ASSERT_GE(bytes.size() - pos, 16u);
    const std::uint64_t len = Le(bytes, pos, 8);
    EXPECT_EQ(Le(bytes, pos + 8, 4), MaskCrc(Crc32c(bytes.data() + pos, 8)));
    ASSERT_LE(pos + 12 + len + 4, bytes.size());
    const std::string data = bytes.substr(pos + 12, len);
    EXPECT_EQ(Le(bytes, pos + 12 + len, 4), MaskCrc(Crc32c(data.data(), data.size())));
    records.push_back(data);
    pos += 12 + len + 4;
  }
  EXPECT_EQ(pos, bytes.size());
  ASSERT_EQ(records.size(), 3u);

  Event e;
  ASSERT_TRUE(e.ParseFromString(records[0]));
  EXPECT_EQ(e.file_version(), "brain.Event:2");
  EXPECT_GT(e.wall_time(), 1.5e9);

  ASSERT_TRUE(e.ParseFromString(records[1]));
  EXPECT_EQ(e.step(), 100);
  ASSERT_TRUE(e.has_summary());
  ASSERT_EQ(e.summary().value_size(), 2);
  EXPECT_EQ(e.summary().value(0).tag(), "loss");
  EXPECT_FLOAT_EQ(e.summary().value(0).simple_value(), 0.5f);
  EXPECT_EQ(e.summary().value(1).tag(), "mean_q");
  EXPECT_FLOAT_EQ(e.summary().value(1).simple_value(), 1.25f);

  ASSERT_TRUE(e.ParseFromString(records[2]));
  EXPECT_EQ(e.step(), 200);
  ASSERT_EQ(e.summary().value_size(), 2);
  EXPECT_EQ(e.summary().value(1).tag(), "eval/a");
  EXPECT_FLOAT_EQ(e.summary().value(1).simple_value(), -3.0f);

  auto parsed = ParseRecords(bytes);
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(*parsed, records);
}

// TensorBoard tells a scalar from a value-less Summary.Value by the presence of field 2, so
// a zero must be on the wire like any other value (a plain proto3 float would omit it).
TEST_F(TbWriterTest, WritesAZeroAsAValueOnTheWire) {
  std::string path;
  {
    auto w = TbWriter::Open(dir_);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    path = w->path();
    ASSERT_TRUE(w->Write(7, {{"zero", 0.0}, {"one", 1.0}, {"negative_zero", -0.0}}).ok());
  }
  auto records = ParseRecords(ReadAll(path));
  ASSERT_TRUE(records.ok()) << records.status().ToString();
  ASSERT_EQ(records->size(), 2u);
  // The bytes themselves: Summary.Value{tag "zero" (field 1), simple_value 0.0f (field 2,
  // fixed32)} inside Summary.value (field 1) inside Event.summary (field 5).
  const std::string zero_value("\x0a\x04zero\x15\x00\x00\x00\x00", 11);
  EXPECT_NE((*records)[1].find("\x0a\x0b" + zero_value), std::string::npos);
  auto wire = DecodeEventWire((*records)[1]);
  ASSERT_TRUE(wire.ok()) << wire.status().ToString();
  EXPECT_EQ(wire->step, 7);
  ASSERT_EQ(wire->values.size(), 3u);
  for (const WireValue& v : wire->values) EXPECT_TRUE(v.has_simple_value) << v.tag;
  EXPECT_EQ(wire->values[0].simple_value, 0.0f);
  EXPECT_EQ(wire->values[1].simple_value, 1.0f);
  EXPECT_TRUE(std::signbit(wire->values[2].simple_value));
  Event e;
  ASSERT_TRUE(e.ParseFromString((*records)[1]));
  EXPECT_EQ(e.summary().value(0).value_case(), SummaryValue::kSimpleValue);

  auto scalars = ReadEventScalars(dir_);
  ASSERT_TRUE(scalars.ok()) << scalars.status().ToString();
  EXPECT_TRUE(CompareScalars({{"zero", 7, "0"}, {"one", 7, "1"}, {"negative_zero", 7, "-0"}}, *scalars).empty());
}

// What the reader is for: it refuses the files the plain proto3 float used to write.
TEST_F(TbWriterTest, TheReaderRejectsAValueWithoutSimpleValue) {
  Event e;
  e.set_step(3);
  e.mutable_summary()->add_value()->set_tag("replay/chunks_rejected");  // no value at all
  std::ofstream(dir_ + "/events.out.tfevents.1.test", std::ios::binary) << FrameRecord(e.SerializeAsString());
  auto wire = DecodeEventWire(e.SerializeAsString());
  ASSERT_TRUE(wire.ok());
  ASSERT_EQ(wire->values.size(), 1u);
  EXPECT_FALSE(wire->values[0].has_simple_value);
  auto scalars = ReadEventScalars(dir_);
  ASSERT_FALSE(scalars.ok());
  EXPECT_NE(scalars.status().message().find("replay/chunks_rejected has no simple_value"), std::string::npos)
      << scalars.status().ToString();
}

TEST(DecodeEventWireTest, RejectsTruncatedBytes) {
  Event e;
  e.set_step(300);
  SummaryValue* v = e.mutable_summary()->add_value();
  v->set_tag("a");
  v->set_simple_value(2.5f);
  const std::string bytes = e.SerializeAsString();
  ASSERT_TRUE(DecodeEventWire(bytes).ok());
  for (std::size_t n = 1; n < bytes.size(); ++n) {
    auto d = DecodeEventWire(bytes.substr(0, n));
    if (d.ok()) EXPECT_LT(d->values.size(), 1u) << n;  // a prefix may end between fields
  }
}

TEST(CompareScalarsTest, NamesMissingTagsCountsValuesAndDoubledSteps) {
  const std::vector<ExpectedScalar> want = {
      {"a", 1, "0"}, {"a", 2, "0.5"}, {"b", 1, "3"}, {"c", std::nullopt, "0"}};
  EXPECT_TRUE(CompareScalars(want, {{1, "a", 0.f}, {2, "a", 0.5f}, {1, "b", 3.f}, {9, "c", 0.f}}).empty());
  const std::vector<std::string> p =
      CompareScalars(want, {{1, "a", 0.f}, {1, "a", 0.5f}, {1, "b", 3.5f}, {1, "d", 1.f}});
  const std::string all = ::testing::PrintToString(p);
  EXPECT_NE(all.find("a: value 1: CSV 0.5 at 2, events 0.5 at 1"), std::string::npos) << all;
  EXPECT_NE(all.find("a: two values at step 1"), std::string::npos) << all;
  EXPECT_NE(all.find("b: value 0"), std::string::npos) << all;
  EXPECT_NE(all.find("c: 1 CSV values, none in the events"), std::string::npos) << all;
  EXPECT_NE(all.find("d: 1 values in the events, not in the CSV"), std::string::npos) << all;
  EXPECT_EQ(p.size(), 5u) << all;
}

TEST(SameValueTest, AllowsThePrintedDigitsAndFloatRoundingOnly) {
  EXPECT_TRUE(SameValue("0", 0.f));
  EXPECT_FALSE(SameValue("0", 1e-30f));  // a zero is a zero
  EXPECT_TRUE(SameValue("0.00", 0.004f));
  EXPECT_FALSE(SameValue("0.00", 0.006f));
  EXPECT_TRUE(SameValue("2.39576", 2.395764f));
  EXPECT_FALSE(SameValue("2.39576", 2.3958f));
  EXPECT_TRUE(SameValue("1.5e-05", 1.5e-5f));
  EXPECT_TRUE(SameValue("123457", 123456.7f));  // %.6g
  EXPECT_TRUE(SameValue("16777217", 16777216.f));  // float32 rounding
  EXPECT_FALSE(SameValue("x", 0.f));
  EXPECT_TRUE(SameValue("nan", std::nanf("")));
}

TEST(ParseRecordsTest, DetectsCorruptedDataAndLengthAndTruncation) {
  const std::string good = FrameRecord("hello") + FrameRecord("world");
  ASSERT_TRUE(ParseRecords(good).ok());
  std::string bad_data = good;
  bad_data[12] ^= 1;
  EXPECT_NE(ParseRecords(bad_data).status().message().find("data checksum"), std::string::npos);
  std::string bad_len = good;
  bad_len[0] ^= 1;
  EXPECT_NE(ParseRecords(bad_len).status().message().find("length checksum"), std::string::npos);
  EXPECT_NE(ParseRecords(good.substr(0, good.size() - 2)).status().message().find("truncated"),
            std::string::npos);
}

TEST(TbWriterOpenTest, FailsWithThePathWhenTheDirectoryIsMissing) {
  auto w = TbWriter::Open("/nonexistent/camrl_tb_dir");
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.status().message().find("/nonexistent/camrl_tb_dir"), std::string::npos);
}

}  // namespace
}  // namespace camrl::tb
