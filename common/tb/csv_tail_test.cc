#include "common/tb/csv_tail.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace camrl::tb {
namespace {

class CsvTail : public ::testing::Test {
 protected:
  void TearDown() override { std::filesystem::remove(path_); }
  const std::string& Write(const std::string& text) {
    std::ofstream(path_, std::ios::binary) << text;
    return path_;
  }
  std::string path_ = (std::filesystem::temp_directory_path() /
                       ("camrl_" + std::to_string(::getpid()) + "_csv_tail.csv")).string();
};

TEST_F(CsvTail, LastCompleteLinesNumberOfTheNamedColumn) {
  EXPECT_EQ(LastCsvNumber(Write("update,wall_s\n1,2.5\n2,7.25\n"), "wall_s"), 7.25);
  EXPECT_EQ(LastCsvNumber(path_, "update"), 2.0);
  // A line torn by a crash (no newline) is skipped, as is a data line without the number.
  EXPECT_EQ(LastCsvNumber(Write("update,wall_s\n1,2.5\n2,\n3,9"), "wall_s"), 2.5);
  EXPECT_EQ(LastCsvNumber(Write("a,wall_s,b\r\n1,3,x\r\n"), "wall_s"), 3.0);
}

TEST_F(CsvTail, NothingWhenThereIsNoSuchValue) {
  EXPECT_EQ(LastCsvNumber(path_, "wall_s"), std::nullopt);  // no file
  EXPECT_EQ(LastCsvNumber(Write(""), "wall_s"), std::nullopt);
  EXPECT_EQ(LastCsvNumber(Write("update,wall_s\n"), "wall_s"), std::nullopt);
  EXPECT_EQ(LastCsvNumber(Write("update,wall_s\n1,2\n"), "wall"), std::nullopt);
  EXPECT_EQ(LastCsvNumber(Write("update,wall_s\n1,abc\n"), "wall_s"), std::nullopt);
}

TEST_F(CsvTail, ReadsOnlyTheTailOfALongFile) {
  std::string text = "wall_s,role\n";
  for (int i = 0; i < 20000; ++i) text += std::to_string(i) + ".5,replay\n";
  EXPECT_EQ(LastCsvNumber(Write(text), "wall_s"), 19999.5);
  // One line longer than the window: the window cuts it, so there is no complete line.
  EXPECT_EQ(LastCsvNumber(Write("wall_s,x\n1," + std::string(70000, 'y') + "\n"), "wall_s"), std::nullopt);
}

}  // namespace
}  // namespace camrl::tb
