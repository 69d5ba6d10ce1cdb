// Replays the committed seed corpus (fuzz/corpus/<target>/) and every input a fuzzer ever
// crashed on (fuzz/crashes/<target>/) through the fuzz entry points, in the normal build.
// A file named ok_* must be accepted, bad_* and every crash input must come back as an
// error status; any of them crashing fails the whole test binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_targets.h"

namespace camrl::fuzz {
namespace {

namespace fs = std::filesystem;
using EntryPoint = Status (*)(const std::uint8_t*, std::size_t);

struct Target {
  const char* name;
  EntryPoint run;
};
const Target kTargets[] = {{"config", FuzzConfig},
                           {"checkpoint", FuzzCheckpoint},
                           {"hpid", FuzzHpid},
                           {"messages", FuzzMessages}};

fs::path FuzzDir() {
  const char* s = std::getenv("CAMRL_SOURCE_DIR");
  return fs::path(s ? s : ".") / "fuzz";
}

std::vector<fs::path> Files(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && e.path().filename().string()[0] != '.') out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

Status RunFile(const Target& t, const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  const std::string data = bytes.str();
  return t.run(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
}

bool StartsWith(const fs::path& p, const char* prefix) {
  return p.filename().string().rfind(prefix, 0) == 0;
}

class FuzzRegressionTest : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzRegressionTest, SeedCorpusIsJudgedAsItsNamesSay) {
  const std::vector<fs::path> files = Files(FuzzDir() / "corpus" / GetParam().name);
  ASSERT_GE(files.size(), 3u) << "seed corpus missing: " << (FuzzDir() / "corpus" / GetParam().name);
  int accepted = 0, rejected = 0;
  for (const fs::path& f : files) {
    const Status s = RunFile(GetParam(), f);
    (s.ok() ? accepted : rejected)++;
    if (StartsWith(f, "ok_")) EXPECT_TRUE(s.ok()) << f << ": " << s.ToString();
    if (StartsWith(f, "bad_")) {
      EXPECT_FALSE(s.ok()) << f << " was accepted";
      EXPECT_FALSE(s.message().empty()) << f;
    }
  }
  // A corpus must exercise both the accepting and the rejecting paths.
  EXPECT_GT(accepted, 0) << GetParam().name;
  EXPECT_GT(rejected, 0) << GetParam().name;
}

TEST_P(FuzzRegressionTest, EveryInputThatOnceCrashedIsNowAnError) {
  for (const fs::path& f : Files(FuzzDir() / "crashes" / GetParam().name)) {
    const Status s = RunFile(GetParam(), f);
    if (StartsWith(f, "ok_")) {
      EXPECT_TRUE(s.ok()) << f << ": " << s.ToString();
    } else {
      EXPECT_FALSE(s.ok()) << f << " was accepted";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegressionTest, ::testing::ValuesIn(kTargets),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace camrl::fuzz
