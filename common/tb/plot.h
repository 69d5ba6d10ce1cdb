// `camrl plot`: training curves from a run's metrics.csv (learner/run_dir.h MetricsCsv),
// drawn as a PNG: loss (log scale when positive), mean Q, and the evaluation errors a/b
// (tilt/pan degrees on DCS, position/zoom pixels on CCS) against the update count.
// The header is OpenCV-free; only plot.cc draws.
#ifndef CAMRL_COMMON_TB_PLOT_H_
#define CAMRL_COMMON_TB_PLOT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::tb {

struct MetricsSeries {
  // One entry per training row (eval columns empty). Evaluation rows repeat the loss of a
  // single batch rather than the interval mean, so they are left out, unless the file has
  // no training rows at all.
  std::vector<double> update, loss, mean_q;
  // One entry per evaluation row (eval_a not empty). The mean final error (the paper's e)
  // and the greedy episode reward are optional columns: NaN where the file lacks them.
  std::vector<double> eval_update, eval_a, eval_b, eval_final_error, eval_episode_reward;
};

// A generic figure: panels stacked vertically, each with named curves over a shared x.
struct PlotCurve {
  std::string name;  // legend entry ("" for none)
  std::vector<double> x, y;
  int bgr = -1;  // colour 0xBBGGRR; -1 picks the next of a fixed palette
};
struct PlotPanel {
  std::string title;
  std::vector<PlotCurve> curves;
  bool allow_log = false;  // log y when all values are positive and span > 30x
};
// Draws the panels (one under the other, `title` on top) and writes a PNG to `path`.
Status WritePanelsPng(const std::vector<PlotPanel>& panels, const std::string& title,
                      const std::string& path);

// Parses metrics.csv text. Columns are found by header name (update, loss, mean_q, eval_a,
// eval_b are required; eval_mean_final_error and eval_mean_episode_reward are read when
// present; others are ignored). Errors are one line naming `source`, the line
// and column, e.g. "run/metrics.csv:7: column 'loss': 'x' is not a number".
StatusOr<MetricsSeries> ParseMetricsCsv(const std::string& text, const std::string& source);
// Reads and parses a file; NotFound when it is missing.
StatusOr<MetricsSeries> ReadMetricsCsv(const std::string& path);
// Draws loss, mean Q, eval error a/b and (when present) the eval episode reward, and writes
// a PNG to `path`. `title` goes on top.
Status WritePlotPng(const MetricsSeries& series, const std::string& title, const std::string& path);

}  // namespace camrl::tb

#endif  // CAMRL_COMMON_TB_PLOT_H_
