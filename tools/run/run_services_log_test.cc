#include "tools/run/run_services_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/tb/event_file_check.h"
#include "common/tb/tb_writer.h"
#include "idl/tb_event.pb.h"

namespace camrl::cli {
namespace {

namespace fs = std::filesystem;
using transport::RoleStats;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

RoleStats Stats(const std::string& role, std::uint32_t id, std::uint64_t t,
                std::vector<std::pair<std::string, double>> values) {
  RoleStats r;
  r.role = role;
  r.id = id;
  r.time_ns = t;
  r.values = std::move(values);
  return r;
}

class ServicesLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("camrl_services_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<tb::Event> Events() {
    std::vector<tb::Event> events;
    for (const auto& entry : fs::directory_iterator(dir_ + "/services")) {
      auto records = tb::ParseRecords(ReadAll(entry.path().string()));
      EXPECT_TRUE(records.ok()) << records.status().ToString();
      if (!records.ok()) continue;
      for (const std::string& r : *records) {
        tb::Event e;
        EXPECT_TRUE(e.ParseFromString(r));
        events.push_back(e);
      }
    }
    return events;
  }
  std::string dir_;
};

TEST_F(ServicesLogTest, WritesEachNewMessageOnceToTheCsvAndToTensorBoard) {
  auto log = ServicesLog::Open(dir_);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  const RoleStats replay1 = Stats("replay", 0, 100, {{"chunks_staged", 3}, {"size", 640}});
  const RoleStats learner1 = Stats("learner", 0, 200, {{"updates", 1500}});
  const RoleStats actor1 = Stats("actor", 2, 300, {{"steps_per_s", 41.5}});
  EXPECT_EQ((*log)->Record({replay1, learner1, actor1}, 10.0), 4u);
  // Nothing new from anyone: nothing written.
  EXPECT_EQ((*log)->Record({replay1, learner1, actor1}, 20.0), 0u);
  // Only the replay published again; the learner's step is still 1500.
  const RoleStats replay2 = Stats("replay", 0, 101, {{"chunks_staged", 17}, {"size", 900}});
  EXPECT_EQ((*log)->Record({replay2, learner1, actor1}, 30.0), 2u);
  EXPECT_EQ((*log)->rows(), 6u);
  EXPECT_EQ((*log)->write_errors(), 0u);

  const std::vector<std::string> lines = Lines(ReadAll(dir_ + "/services.csv"));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0], "wall_s,role,id,key,value");
  EXPECT_EQ(lines[1], "10.000,replay,0,chunks_staged,3");
  EXPECT_EQ(lines[2], "10.000,replay,0,size,640");
  EXPECT_EQ(lines[3], "10.000,learner,0,updates,1500");
  EXPECT_EQ(lines[4], "10.000,actor,2,steps_per_s,41.5");
  EXPECT_EQ(lines[5], "30.000,replay,0,chunks_staged,17");
  EXPECT_EQ(lines[6], "30.000,replay,0,size,900");

  const std::vector<tb::Event> events = Events();
  ASSERT_EQ(events.size(), 5u);  // file version + 3 services + the replay again
  EXPECT_EQ(events[0].file_version(), "brain.Event:2");
  ASSERT_EQ(events[1].summary().value_size(), 2);
  EXPECT_EQ(events[1].summary().value(0).tag(), "replay/chunks_staged");
  EXPECT_EQ(events[1].step(), 1500);  // the learner's updates, found before any service is written
  EXPECT_EQ(events[3].summary().value(0).tag(), "actor-2/steps_per_s");
  EXPECT_FLOAT_EQ(events[3].summary().value(0).simple_value(), 41.5f);
  EXPECT_EQ(events[4].summary().value(0).tag(), "replay/chunks_staged");
  EXPECT_FLOAT_EQ(events[4].summary().value(0).simple_value(), 17.f);
  // The learner is still at 1500, where the replay already has values: the step after.
  EXPECT_EQ(events[4].step(), 1501);
}

// What TensorBoard needs to show every row: each value as a scalar on the wire (zeros
// included) and one value per tag and step, also while the learner's count stands still
// (waiting for samples, evaluating, finished) or goes back (a learner restarted from an
// older checkpoint).
TEST_F(ServicesLogTest, EveryRowIsAScalarEventAtAStepOfItsOwn) {
  auto log = ServicesLog::Open(dir_);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  std::uint64_t t = 0;
  auto record = [&](double updates, double rejected, double staged) {
    ++t;
    (*log)->Record({Stats("learner", 0, t, {{"updates", updates}, {"rejected_batches", 0}}),
                    Stats("replay", 0, t, {{"chunks_rejected", rejected}, {"chunks_staged", staged}}),
                    Stats("actor", 0, t, {{"final", 0}, {"steps_per_s", staged}})},
                   static_cast<double>(t));
  };
  record(0, 0, 0);
  record(0, 0, 3);
  record(0, 0, 0);
  record(200, 0, 5);
  record(200, 0, 0);
  record(150, 0, 2);  // a restarted learner
  record(400, 0, 0);
  EXPECT_EQ((*log)->write_errors(), 0u);

  auto want = tb::ExpectedFromServicesCsv(dir_ + "/services.csv");
  ASSERT_TRUE(want.ok()) << want.status().ToString();
  ASSERT_EQ(want->size(), 7u * 6u);
  auto got = tb::ReadEventScalars(dir_ + "/services");
  ASSERT_TRUE(got.ok()) << got.status().ToString();  // also: field 2 on the wire, every value
  const std::vector<std::string> problems = tb::CompareScalars(*want, *got);
  EXPECT_TRUE(problems.empty()) << ::testing::PrintToString(problems);
  std::vector<std::int64_t> replay_steps;
  for (const tb::EventScalar& s : *got) {
    if (s.tag == "replay/chunks_staged") replay_steps.push_back(s.step);
  }
  EXPECT_EQ(replay_steps, (std::vector<std::int64_t>{0, 1, 2, 200, 201, 202, 400}));
}

// ... and its clock goes on from the file's last row, so wall_s never runs backwards.
TEST_F(ServicesLogTest, AResumedRunAppendsWithoutASecondHeader) {
  {
    auto log = ServicesLog::Open(dir_);
    ASSERT_TRUE(log.ok());
    (*log)->Record({Stats("replay", 0, 1, {{"size", 1}})}, 1.0);
  }
  {
    auto log = ServicesLog::Open(dir_);
    ASSERT_TRUE(log.ok());
    // A new orchestrator has recorded nothing yet: the same message is new to it.
    (*log)->Record({Stats("replay", 0, 1, {{"size", 2}})}, 2.0);
  }
  const std::vector<std::string> lines = Lines(ReadAll(dir_ + "/services.csv"));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "wall_s,role,id,key,value");
  EXPECT_EQ(lines[1], "1.000,replay,0,size,1");
  EXPECT_EQ(lines[2], "3.000,replay,0,size,2");
}

TEST_F(ServicesLogTest, AnUnwritableRunDirectoryIsAnErrorNamingTheFile) {
  // A run directory that is a regular file: no services.csv can be made in it, even by root.
  const std::string not_a_dir = dir_ + "/plain_file";
  std::ofstream(not_a_dir) << "x";
  auto log = ServicesLog::Open(not_a_dir);
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.status().message().find(not_a_dir + "/services.csv"), std::string::npos)
      << log.status().ToString();
}

TEST(ServicesLogNames, ActorsAndNonZeroIdsCarryTheirId) {
  EXPECT_EQ(ServicesLog::ServiceName("replay", 0), "replay");
  EXPECT_EQ(ServicesLog::ServiceName("learner", 0), "learner");
  EXPECT_EQ(ServicesLog::ServiceName("actor", 0), "actor-0");
  EXPECT_EQ(ServicesLog::ServiceName("replay", 3), "replay-3");
}

}  // namespace
}  // namespace camrl::cli
