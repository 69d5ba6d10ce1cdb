#include "common/cli/progress.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <utility>

namespace camrl::cli {
namespace {

std::string Number(double v) {
  char b[32];
  if (std::fabs(v - std::round(v)) < 1e-9 && std::fabs(v) < 1e15) {
    std::snprintf(b, sizeof(b), "%.0f", v);
  } else {
    std::snprintf(b, sizeof(b), "%.1f", v);
  }
  return b;
}

// "1h02m", "3m05s", "12s" (the format of `camrl run`'s line).
std::string Duration(double s) {
  if (s < 0 || !std::isfinite(s)) return "?";
  const long t = std::lround(s);
  char b[32];
  if (t >= 3600) {
    std::snprintf(b, sizeof(b), "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  } else if (t >= 60) {
    std::snprintf(b, sizeof(b), "%ldm%02lds", t / 60, t % 60);
  } else {
    std::snprintf(b, sizeof(b), "%lds", t);
  }
  return b;
}

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string FormatSeconds(double seconds) { return Duration(seconds); }

std::string FormatCount(double v) {
  char b[32];
  if (v >= 1e6) {
    std::snprintf(b, sizeof(b), "%.2fM", v / 1e6);
  } else if (v >= 1e4) {
    std::snprintf(b, sizeof(b), "%.1fk", v / 1e3);
  } else {
    std::snprintf(b, sizeof(b), "%.0f", v);
  }
  return b;
}

double EtaSeconds(double done, double total, double elapsed_s) {
  if (!(done > 0) || !(elapsed_s > 0) || !(total > 0)) return -1;
  return done >= total ? 0 : (total - done) * elapsed_s / done;
}

std::string FormatProgressLine(const std::string& label, double done, double total, double elapsed_s,
                               const std::string& unit, const std::string& detail) {
  std::string line = label + " " + Number(done);
  char b[96];
  if (total > 0) {
    line += "/" + Number(total);
    std::snprintf(b, sizeof(b), " (%.0f%%)", std::fmin(100.0, 100.0 * done / total));
    line += b;
  }
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0;
  if (rate > 0) {
    const std::string per = unit.empty() ? "/s" : " " + unit + "/s";
    std::snprintf(b, sizeof(b), rate >= 100 ? " %.0f%s" : " %.3g%s", rate, per.c_str());
    line += b;
  }
  line += "  " + Duration(elapsed_s);
  if (total > 0 && done < total) {
    line += "  ETA " + (rate > 0 ? Duration((total - done) / rate) : std::string("?"));
  }
  if (!detail.empty()) line += "  " + detail;
  return line;
}

ProgressBar::ProgressBar(std::string label, double total, ProgressOptions options)
    : label_(std::move(label)), total_(total), options_(std::move(options)) {
  if (!options_.clock) options_.clock = SteadySeconds;
  tty_ = options_.tty >= 0 ? options_.tty == 1 : ::isatty(::fileno(options_.out)) == 1;
  start_s_ = Now();
}

ProgressBar::~ProgressBar() { Break(); }

double ProgressBar::Now() const { return options_.clock(); }

void ProgressBar::Update(double done, const std::string& detail) {
  done_ = done;
  if (options_.quiet || finished_) return;
  const double now = Now();
  const double period = tty_ ? options_.tty_every_s : options_.plain_every_s;
  // The first plain line waits one period too: a command that ends quickly prints only
  // its final line.
  const double since = last_draw_s_ < 0 ? now - start_s_ : now - last_draw_s_;
  if (since < period) return;
  Draw(detail);
}

void ProgressBar::Finish(const std::string& detail) {
  if (finished_) return;
  finished_ = true;
  if (options_.quiet) return;
  Draw(detail);
  Break();
}

void ProgressBar::Break() {
  if (!open_) return;
  std::fputc('\n', options_.out);
  std::fflush(options_.out);
  open_ = false;
}

void ProgressBar::Draw(const std::string& detail) {
  const double now = Now();
  last_draw_s_ = now;
  const std::string line = FormatProgressLine(label_, done_, total_, now - start_s_, options_.unit, detail);
  if (tty_) {
    std::fprintf(options_.out, "\r%s\033[K", line.c_str());
    open_ = true;
  } else {
    std::fprintf(options_.out, "%s\n", line.c_str());
  }
  std::fflush(options_.out);
  ++lines_drawn_;
}

}  // namespace camrl::cli
