#include "common/tb/tb_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
