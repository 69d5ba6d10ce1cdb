// `camrl plot`: training curves from a run's metrics.csv (learner/run_dir.h MetricsCsv),
// drawn as a PNG: loss (log scale when positive), mean Q, and the evaluation errors a/b
// (tilt/pan degrees on DCS, position/zoom pixels on CCS) against the update count; and
// with --services, chosen service stats over time from the run's services.csv.
// The header is OpenCV-free; only plot.cc draws.
#ifndef CAMRL_TOOLS_PLOT_PLOT_H_
#define CAMRL_TOOLS_PLOT_PLOT_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::tb {

struct MetricsSeries {
  // One entry per row with train columns (the means over the updates since the previous
  // row), evaluation rows included. A second row at the same update is left out: in files
  // written before an evaluation shared its interval's row, the evaluation row repeated the
  // update with the loss of a single batch rather than the interval mean.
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

// A run's services.csv (tools/run/run_services_log.h: wall_s,role,id,key,value), grouped
// by "role/key" and then by service id. Each point's `updates` is the learner's update count
// at that time: the learner's "updates" in the same record (the rows sharing its wall_s) or
// the newest before it (0 before any).
inline constexpr char kServicesCsvHeader[] = "wall_s,role,id,key,value";  // writer and reader
struct ServicesSeries {
  struct Curve {
    std::vector<double> wall_s, updates, value;
  };
  std::map<std::string, std::map<std::uint32_t, Curve>> by_key;  // "replay/chunks_staged" -> id
  bool has_learner = false;  // false: `updates` is all 0, plot against minutes instead
};
// Errors name `source` and the line, e.g. "run/services.csv:9: column 'value': 'x' is not a
// number".
StatusOr<ServicesSeries> ParseServicesCsv(const std::string& text, const std::string& source);
StatusOr<ServicesSeries> ReadServicesCsv(const std::string& path);  // NotFound when missing
// The keys `camrl plot --services` draws when given none.
const std::vector<std::string>& DefaultServiceKeys();
// One panel per "role/key" of `keys`, one curve per service of that role ("actor-0", ...),
// against the learner's update count (minutes when the file has no learner rows).
// InvalidArgument naming the key and what the file has when a key has no rows.
Status WriteServicesPng(const ServicesSeries& series, const std::vector<std::string>& keys,
                        const std::string& title, const std::string& path);

}  // namespace camrl::tb

#endif  // CAMRL_TOOLS_PLOT_PLOT_H_
