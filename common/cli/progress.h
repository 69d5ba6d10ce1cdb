// Progress with ETA for the long commands (dataset synth, eval, train-pose, bench *,
// learner, actor): one line, rate-limited, on stderr so stdout stays the command's result.
//
// On a terminal the line is redrawn in place ("\r...\033[K") at most every
// `tty_every_s`; otherwise (a log file, a pipe, `camrl run`'s child logs) a plain line is
// printed at most every `plain_every_s`, so logs stay short. Finish() always prints the
// final line and ends it.
//
//   ProgressBar bar("eval", 500);
//   for (int i = 0; i < 500; ++i) { ...; bar.Update(i + 1); }
//   bar.Finish();
//   -> "eval 500/500 (100%) 83.2/s  6s  done"
//
// Thread safety: one thread at a time. The clock is injectable for tests.
#ifndef CAMRL_COMMON_CLI_PROGRESS_H_
#define CAMRL_COMMON_CLI_PROGRESS_H_

#include <cstdio>
#include <functional>
#include <string>

namespace camrl::cli {

struct ProgressOptions {
  std::FILE* out = stderr;       // where the line goes
  int tty = -1;                  // 1: redraw in place, 0: plain lines, -1: isatty(out)
  double tty_every_s = 0.2;      // redraw period on a terminal
  double plain_every_s = 5.0;    // line period otherwise
  bool quiet = false;            // print nothing at all
  std::string unit;              // "" or e.g. "episodes": shown after the rate ("12.0 episodes/s")
  std::function<double()> clock; // seconds, monotonic; default steady_clock
};

// "label done/total (pct%) rate/s  elapsed  ETA eta | detail"; total <= 0 means unknown
// (no percentage, no ETA). Pure, for tests and for callers that print elsewhere.
std::string FormatProgressLine(const std::string& label, double done, double total, double elapsed_s,
                               const std::string& unit, const std::string& detail);

// "1h02m", "3m05s", "12s"; "?" when negative or not finite.
std::string FormatSeconds(double seconds);

// A count in at most six characters: "9999", "12.3k", "4.56M".
std::string FormatCount(double count);

// Seconds left when `done` of `total` took `elapsed_s` at a steady rate; -1 unknown.
double EtaSeconds(double done, double total, double elapsed_s);

class ProgressBar {
 public:
  ProgressBar(std::string label, double total, ProgressOptions options = {});
  ~ProgressBar();  // ends an open in-place line (does not print a final one)

  // Records `done` units of work; draws when the period has passed. `detail` is appended.
  void Update(double done, const std::string& detail = "");
  // Draws the final line now (with "done" unless `detail` says otherwise) and ends it.
  void Finish(const std::string& detail = "done");
  // Ends an in-place line so other output can follow on its own line; the next Update
  // draws again. Call before printing to the same stream.
  void Break();

  void set_total(double total) { total_ = total; }
  // Records progress without drawing (e.g. the last step before Finish).
  void set_done(double done) { done_ = done; }
  int lines_drawn() const { return lines_drawn_; }

 private:
  void Draw(const std::string& detail);
  double Now() const;

  std::string label_;
  double total_;
  ProgressOptions options_;
  bool tty_;
  double start_s_;
  double last_draw_s_ = -1;
  double done_ = 0;
  bool open_ = false;      // an in-place line is on the terminal
  bool finished_ = false;
  int lines_drawn_ = 0;
};

}  // namespace camrl::cli

#endif  // CAMRL_COMMON_CLI_PROGRESS_H_
