#include "common/cli/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace camrl::cli {
namespace {

std::string ReadAll(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char b[4096];
  std::size_t n;
  while ((n = std::fread(b, 1, sizeof(b), f)) > 0) s.append(b, n);
  return s;
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(ProgressLine, ShowsCountPercentRateAndEta) {
  // 100 of 400 in 10 s: 10/s, 300 left -> 30 s.
  EXPECT_EQ(FormatProgressLine("eval", 100, 400, 10, "episodes", "x"),
            "eval 100/400 (25%) 10 episodes/s  10s  ETA 30s  x");
  EXPECT_EQ(FormatProgressLine("bench", 2, 0, 4, "", ""), "bench 2 0.5/s  4s");
}

TEST(ProgressLine, SaysUnknownEtaBeforeAnyProgress) {
  EXPECT_NE(FormatProgressLine("synth", 0, 10, 3, "", "").find("ETA ?"), std::string::npos);
}

TEST(ProgressLine, DropsEtaWhenDone) {
  EXPECT_EQ(FormatProgressLine("x", 10, 10, 125, "", "done"), "x 10/10 (100%) 0.08/s  2m05s  done");
}

TEST(ProgressLine, EtaAssumesTheRateSoFar) {
  EXPECT_DOUBLE_EQ(EtaSeconds(25, 100, 10), 30);
  EXPECT_EQ(EtaSeconds(0, 100, 10), -1);
  EXPECT_EQ(EtaSeconds(100, 100, 10), 0);
  EXPECT_EQ(FormatSeconds(3725), "1h02m");
  EXPECT_EQ(FormatSeconds(-1), "?");
}

TEST(ProgressLine, CountsStayShort) {
  EXPECT_EQ(FormatCount(9999), "9999");
  EXPECT_EQ(FormatCount(12345), "12.3k");
  EXPECT_EQ(FormatCount(4561000), "4.56M");
}

TEST(ProgressBar, PlainOutputIsRateLimitedToItsPeriod) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  double now = 0;
  ProgressOptions o;
  o.out = f;
  o.tty = 0;
  o.plain_every_s = 5;
  o.clock = [&] { return now; };
  ProgressBar bar("work", 100, o);
  for (int i = 1; i <= 100; ++i) {  // 100 updates over 20 s: lines at 5, 10, 15, 20 s
    now = i * 0.2;
    bar.Update(i);
  }
  bar.Finish();
  const std::string out = ReadAll(f);
  std::fclose(f);
  EXPECT_EQ(Count(out, "\n"), 5) << out;
  EXPECT_EQ(Count(out, "\r"), 0) << out;
  EXPECT_NE(out.find("work 25/100 (25%) 5/s  5s  ETA 15s\n"), std::string::npos) << out;
  EXPECT_NE(out.find("work 100/100 (100%) 5/s  20s  done\n"), std::string::npos) << out;
}

TEST(ProgressBar, QuickCommandPrintsOnlyTheFinalLine) {
  std::FILE* f = std::tmpfile();
  double now = 0;
  ProgressOptions o;
  o.out = f;
  o.tty = 0;
  o.clock = [&] { return now; };
  ProgressBar bar("quick", 3, o);
  for (int i = 1; i <= 3; ++i) {
    now = i * 0.1;
    bar.Update(i);
  }
  bar.Finish();
  const std::string out = ReadAll(f);
  std::fclose(f);
  EXPECT_EQ(Count(out, "\n"), 1) << out;
  EXPECT_EQ(bar.lines_drawn(), 1);
}

TEST(ProgressBar, TerminalRedrawsInPlaceAndEndsTheLineOnce) {
  std::FILE* f = std::tmpfile();
  double now = 0;
  ProgressOptions o;
  o.out = f;
  o.tty = 1;
  o.tty_every_s = 1;
  o.clock = [&] { return now; };
  {
    ProgressBar bar("tty", 10, o);
    for (int i = 1; i <= 10; ++i) {
      now = i;
      bar.Update(i);
    }
    bar.Finish();
  }  // the destructor must not add a second newline
  const std::string out = ReadAll(f);
  std::fclose(f);
  EXPECT_EQ(Count(out, "\r"), 11) << out;
  EXPECT_EQ(Count(out, "\033[K"), 11);
  EXPECT_EQ(Count(out, "\n"), 1);
  EXPECT_EQ(out.back(), '\n');
}

TEST(ProgressBar, BreakEndsAnOpenLineSoOtherOutputStartsOnItsOwn) {
  std::FILE* f = std::tmpfile();
  double now = 0;
  ProgressOptions o;
  o.out = f;
  o.tty = 1;
  o.tty_every_s = 0;
  o.clock = [&] { return now; };
  ProgressBar bar("b", 4, o);
  now = 1;
  bar.Update(1);
  bar.Break();
  bar.Break();  // idempotent
  std::fputs("message\n", f);
  const std::string out = ReadAll(f);
  std::fclose(f);
  EXPECT_NE(out.find("ETA 3s\033[K\nmessage\n"), std::string::npos) << out;
}

TEST(ProgressBar, QuietPrintsNothing) {
  std::FILE* f = std::tmpfile();
  double now = 0;
  ProgressOptions o;
  o.out = f;
  o.quiet = true;
  o.clock = [&] { return now; };
  ProgressBar bar("q", 2, o);
  now = 100;
  bar.Update(1);
  bar.Finish();
  EXPECT_EQ(ReadAll(f), "");
  std::fclose(f);
}

}  // namespace
}  // namespace camrl::cli
