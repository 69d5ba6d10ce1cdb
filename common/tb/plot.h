// `camrl plot`: training curves from a run's metrics.csv (learner/run_dir.h MetricsCsv),
// drawn as a PNG: loss (log scale when positive), mean Q, and the evaluation errors a/b
// (tilt/pan degrees on DCS, position/zoom pixels on CCS) against the update count.
// The header is OpenCV-free; only plot.cc draws.
#ifndef CAMRL_COMMON_TB_PLOT_H_
#define CAMRL_COMMON_TB_PLOT_H_

#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::tb {

struct MetricsSeries {
  // One entry per training row (eval columns empty). Evaluation rows repeat the loss of a
  // single batch rather than the interval mean, so they are left out, unless the file has
  // no training rows at all.
  std::vector<double> update, loss, mean_q;
  // One entry per evaluation row (eval_a not empty).
  std::vector<double> eval_update, eval_a, eval_b;
};

// Parses metrics.csv text. Columns are found by header name (update, loss, mean_q, eval_a,
// eval_b are required; others are ignored). Errors are one line naming `source`, the line
// and column, e.g. "run/metrics.csv:7: column 'loss': 'x' is not a number".
StatusOr<MetricsSeries> ParseMetricsCsv(const std::string& text, const std::string& source);
// Reads and parses a file; NotFound when it is missing.
StatusOr<MetricsSeries> ReadMetricsCsv(const std::string& path);
// Draws the three panels and writes a PNG to `path`. `title` goes on top.
Status WritePlotPng(const MetricsSeries& series, const std::string& title, const std::string& path);

}  // namespace camrl::tb

#endif  // CAMRL_COMMON_TB_PLOT_H_
