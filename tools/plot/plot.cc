#include "tools/plot/plot.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/image/image_codec.h"
#include "common/messages/stats_schema.h"

namespace camrl::tb {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

bool ParseDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(*v);
}

struct Curve {
  const std::vector<double>* x;
  const std::vector<double>* y;
  cv::Scalar color;
  std::string name;
};

// Tick positions covering [lo, hi] with a 1/2/5 x 10^k step, about `n` of them.
std::vector<double> NiceTicks(double lo, double hi, int n) {
  const double raw = (hi - lo) / std::max(1, n);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return t;
}

std::string Label(double v) {
  char buf[32];
  if (v != 0 && (std::abs(v) >= 1e7 || std::abs(v) < 1e-3)) {
    std::snprintf(buf, sizeof buf, "%.0e", v);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

void Text(cv::Mat* img, const std::string& s, cv::Point p, double scale = 0.4,
          cv::Scalar color = cv::Scalar(0, 0, 0)) {
  cv::putText(*img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

int TextWidth(const std::string& s, double scale = 0.4) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width;
}

// One panel: frame, ticks with labels, grid, curves, legend. Log y uses log10 values.
void DrawPanel(cv::Mat* img, cv::Rect area, const std::string& title, double x_lo, double x_hi,
               const std::vector<Curve>& curves, bool allow_log) {
  // Legend entries fill rows as wide as the plot, under the title; the plot starts below them.
  const int plot_x = area.x + 70, plot_w = area.width - 110, row_h = 15;
  std::vector<std::vector<const Curve*>> legend(1);
  int row_w = 0;
  for (const Curve& c : curves) {
    if (c.name.empty()) continue;
    const int entry = TextWidth(c.name) + 30;
    if (row_w > 0 && row_w + entry > plot_w) {
      legend.emplace_back();
      row_w = 0;
    }
    legend.back().push_back(&c);
    row_w += entry;
  }
  const int legend_rows = legend.front().empty() ? 0 : static_cast<int>(legend.size());
  const cv::Rect plot(plot_x, area.y + 25 + legend_rows * row_h, plot_w,
                      area.height - 55 - legend_rows * row_h);
  Text(img, title, cv::Point(plot.x, area.y + 16), 0.5);
  cv::rectangle(*img, plot, cv::Scalar(0, 0, 0), 1);
  double y_lo = INFINITY, y_hi = -INFINITY;
  bool positive = true;
  for (const Curve& c : curves) {
    for (double v : *c.y) {
      y_lo = std::min(y_lo, v);
      y_hi = std::max(y_hi, v);
      positive = positive && v > 0;
    }
  }
  if (!std::isfinite(y_lo)) {
    Text(img, "no data", cv::Point(plot.x + plot.width / 2 - 25, plot.y + plot.height / 2), 0.5);
    return;
  }
  const bool log_y = allow_log && positive && y_hi / y_lo > 30;
  auto ty = [log_y](double v) { return log_y ? std::log10(v) : v; };
  double lo = ty(y_lo), hi = ty(y_hi);
  if (hi - lo < 1e-12) {
    lo -= 0.5 + std::abs(lo) * 0.05;
    hi += 0.5 + std::abs(hi) * 0.05;
  }
  const double pad = (hi - lo) * 0.05;
  lo -= pad;
  hi += pad;
  if (x_hi - x_lo < 1e-12) x_hi = x_lo + 1;
  auto px = [&](double x) { return plot.x + static_cast<int>(std::lround((x - x_lo) / (x_hi - x_lo) * plot.width)); };
  auto py = [&](double y) {
    return plot.y + plot.height - static_cast<int>(std::lround((ty(y) - lo) / (hi - lo) * plot.height));
  };
  const cv::Scalar grid(225, 225, 225);
  if (log_y) {
    for (int k = static_cast<int>(std::ceil(lo)); k <= static_cast<int>(std::floor(hi)); ++k) {
      const int y = py(std::pow(10.0, k));
      cv::line(*img, {plot.x + 1, y}, {plot.x + plot.width - 1, y}, grid);
      cv::line(*img, {plot.x - 4, y}, {plot.x, y}, cv::Scalar(0, 0, 0));
      const std::string s = "1e" + std::to_string(k);
      Text(img, s, {plot.x - 8 - TextWidth(s), y + 4});
    }
    Text(img, "(log)", {area.x + 4, plot.y + 10}, 0.35, cv::Scalar(90, 90, 90));
  } else {
    for (double v : NiceTicks(lo, hi, 5)) {
      const int y = py(v);
      cv::line(*img, {plot.x + 1, y}, {plot.x + plot.width - 1, y}, grid);
      cv::line(*img, {plot.x - 4, y}, {plot.x, y}, cv::Scalar(0, 0, 0));
      Text(img, Label(v), {plot.x - 8 - TextWidth(Label(v)), y + 4});
    }
  }
  for (double v : NiceTicks(x_lo, x_hi, 8)) {
    const int x = px(v);
    cv::line(*img, {x, plot.y + 1}, {x, plot.y + plot.height - 1}, grid);
    cv::line(*img, {x, plot.y + plot.height}, {x, plot.y + plot.height + 4}, cv::Scalar(0, 0, 0));
    Text(img, Label(v), {x - TextWidth(Label(v)) / 2, plot.y + plot.height + 17});
  }
  cv::rectangle(*img, plot, cv::Scalar(0, 0, 0), 1);
  for (const Curve& c : curves) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < c.x->size(); ++i) pts.emplace_back(px((*c.x)[i]), py((*c.y)[i]));
    if (pts.size() == 1) cv::circle(*img, pts[0], 3, c.color, cv::FILLED, cv::LINE_8);
    if (pts.size() > 1) cv::polylines(*img, pts, false, c.color, 2, cv::LINE_8);
  }
  for (int r = 0; r < legend_rows; ++r) {
    int x = plot.x;
    const int y = area.y + 16 + (r + 1) * row_h;
    for (const Curve* c : legend[r]) {
      cv::line(*img, {x, y - 4}, {x + 18, y - 4}, c->color, 2);
      Text(img, c->name, {x + 22, y});
      x += TextWidth(c->name) + 30;
    }
  }
}

// The whole file; NotFound naming it (and what it should be) when it cannot be opened.
StatusOr<std::string> ReadCsvFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open (missing " + what + "?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

StatusOr<MetricsSeries> ParseMetricsCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.empty()) return InvalidArgumentError(source + ": empty file, no header");
  const std::vector<std::string> header = SplitCsv(line);
  auto col = [&](const std::string& name) {
    auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int c_update = col("update"), c_loss = col("loss"), c_q = col("mean_q");
  const int c_a = col("eval_a"), c_b = col("eval_b");
  const int c_fe = col("eval_mean_final_error"), c_er = col("eval_mean_episode_reward");
  for (const char* need : {"update", "loss", "mean_q", "eval_a", "eval_b"}) {
    if (col(need) < 0) return InvalidArgumentError(source + ":1: header has no column '" + need + "'");
  }
  MetricsSeries s;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = SplitCsv(line);
    const std::string where = source + ":" + std::to_string(n) + ": ";
    if (f.size() != header.size()) {
      return InvalidArgumentError(where + "has " + std::to_string(f.size()) + " fields, header has " +
                                  std::to_string(header.size()));
    }
    auto num = [&](int c, double* v) -> Status {
      if (!ParseDouble(f[c], v)) {
        return InvalidArgumentError(where + "column '" + header[c] + "': '" + f[c] + "' is not a number");
      }
      return Status::Ok();
    };
    double u;
    CAMRL_RETURN_IF_ERROR(num(c_update, &u));
    // A row without train columns (an evaluation with no update since the previous row)
    // adds no training point, nor does a second row at the same update: files written
    // before evaluations shared their interval's row repeat the update in an evaluation
    // row that carries a single batch's loss, and the first row's interval mean is the one
    // the curve is made of.
    const bool repeat = !s.update.empty() && s.update.back() == u;
    if ((!f[c_loss].empty() || !f[c_q].empty()) && !repeat) {
      double loss, q;
      CAMRL_RETURN_IF_ERROR(num(c_loss, &loss));
      CAMRL_RETURN_IF_ERROR(num(c_q, &q));
      s.update.push_back(u);
      s.loss.push_back(loss);
      s.mean_q.push_back(q);
    }
    if (!f[c_a].empty() || !f[c_b].empty()) {
      double a, b;
      CAMRL_RETURN_IF_ERROR(num(c_a, &a));
      CAMRL_RETURN_IF_ERROR(num(c_b, &b));
      s.eval_update.push_back(u);
      s.eval_a.push_back(a);
      s.eval_b.push_back(b);
      double fe = NAN, er = NAN;
      if (c_fe >= 0 && !f[c_fe].empty()) CAMRL_RETURN_IF_ERROR(num(c_fe, &fe));
      if (c_er >= 0 && !f[c_er].empty()) CAMRL_RETURN_IF_ERROR(num(c_er, &er));
      s.eval_final_error.push_back(fe);
      s.eval_episode_reward.push_back(er);
    }
  }
  if (s.update.empty()) return InvalidArgumentError(source + ": no data rows after the header");
  return s;
}

StatusOr<MetricsSeries> ReadMetricsCsv(const std::string& path) {
  CAMRL_ASSIGN_OR_RETURN(std::string text, ReadCsvFile(path, "metrics.csv"));
  return ParseMetricsCsv(text, path);
}

Status WritePanelsPng(const std::vector<PlotPanel>& panels, const std::string& title,
                      const std::string& path) {
  if (panels.empty()) return InvalidArgumentError(path + ": nothing to plot (no panels)");
  static const cv::Scalar kColors[] = {{0, 0, 220},   {220, 0, 160}, {200, 80, 0},   {0, 140, 0},
                                       {0, 140, 200}, {120, 120, 0}, {90, 90, 90},   {0, 90, 160},
                                       {160, 0, 0},   {0, 200, 120}, {150, 60, 200}, {40, 40, 130}};
  constexpr int kNumColors = sizeof(kColors) / sizeof(kColors[0]);
  const int w = 1000, panel_h = 300, top = 36;
  cv::Mat img(top + static_cast<int>(panels.size()) * panel_h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double title_scale = 0.6;  // smaller, down to 0.35, until the title fits the width
  while (title_scale > 0.35 && TextWidth(title, title_scale) > w - 24) title_scale -= 0.05;
  Text(&img, title, {12, 24}, title_scale);
  double x_lo = 0, x_hi = -INFINITY;
  for (const PlotPanel& p : panels) {
    for (const PlotCurve& c : p.curves) {
      for (double x : c.x) x_hi = std::max(x_hi, x), x_lo = std::min(x_lo, x);
    }
  }
  if (!std::isfinite(x_hi)) x_hi = 1;
  // NaN points (a column missing in some rows) are dropped per curve, not drawn as zeros.
  std::vector<std::vector<std::pair<std::vector<double>, std::vector<double>>>> kept(panels.size());
  for (std::size_t i = 0; i < panels.size(); ++i) {
    std::vector<Curve> curves;
    kept[i].resize(panels[i].curves.size());
    for (std::size_t k = 0; k < panels[i].curves.size(); ++k) {
      const PlotCurve& c = panels[i].curves[k];
      auto& [xs, ys] = kept[i][k];
      for (std::size_t j = 0; j < c.x.size() && j < c.y.size(); ++j) {
        if (std::isfinite(c.x[j]) && std::isfinite(c.y[j])) xs.push_back(c.x[j]), ys.push_back(c.y[j]);
      }
      const cv::Scalar color =
          c.bgr < 0 ? kColors[k % kNumColors]
                    : cv::Scalar((c.bgr >> 16) & 0xff, (c.bgr >> 8) & 0xff, c.bgr & 0xff);
      curves.push_back({&xs, &ys, color, c.name});
    }
    DrawPanel(&img, {0, top + static_cast<int>(i) * panel_h, w, panel_h}, panels[i].title, x_lo,
              x_hi, curves, panels[i].allow_log);
  }
  return image::WriteImage(path, img);
}

StatusOr<ServicesSeries> ParseServicesCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.empty()) return InvalidArgumentError(source + ": empty file, no header");
  if (line.back() == '\r') line.pop_back();
  if (line != kServicesCsvHeader) {
    return InvalidArgumentError(source + ":1: header is '" + line + "', expected '" + kServicesCsvHeader + "'");
  }
  struct Row {
    double wall_s, value;
    std::string role, key;
    std::uint32_t id;
  };
  std::vector<Row> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line == "\r") continue;
    if (line.back() == '\r') line.pop_back();
    const std::vector<std::string> f = SplitCsv(line);
    const std::string where = source + ":" + std::to_string(n) + ": ";
    if (f.size() != 5) return InvalidArgumentError(where + "has " + std::to_string(f.size()) + " fields, not 5");
    Row r;
    double id = 0;
    if (!ParseDouble(f[0], &r.wall_s)) return InvalidArgumentError(where + "column 'wall_s': '" + f[0] + "' is not a number");
    if (!ParseDouble(f[2], &id) || id < 0 || id > 4294967295.0 || id != std::floor(id)) {
      return InvalidArgumentError(where + "column 'id': '" + f[2] + "' is not a service id");
    }
    if (!ParseDouble(f[4], &r.value)) return InvalidArgumentError(where + "column 'value': '" + f[4] + "' is not a number");
    if (f[1].empty() || f[3].empty()) return InvalidArgumentError(where + "empty role or key");
    r.id = static_cast<std::uint32_t>(id);
    r.role = f[1];
    r.key = f[3];
    rows.push_back(std::move(r));
  }
  if (rows.empty()) return InvalidArgumentError(source + ": no data rows after the header");
  // One record of the log is a run of rows with the same wall_s; its rows take the learner's
  // count of that record, or the previous one when the learner published nothing new. (File
  // order, not wall_s order: a resumed run's writer continues the file's clock, but files
  // written before it did restarted at 0.)
  ServicesSeries s;
  double updates = 0;
  for (std::size_t b = 0; b < rows.size();) {
    std::size_t e = b;
    while (e < rows.size() && rows[e].wall_s == rows[b].wall_s) ++e;
    for (std::size_t i = b; i < e; ++i) {
      if (rows[i].role == "learner" && rows[i].key == stats::learner::kUpdates.name) {
        updates = rows[i].value;
        s.has_learner = true;
      }
    }
    for (std::size_t i = b; i < e; ++i) {
      const Row& r = rows[i];
      ServicesSeries::Curve& c = s.by_key[r.role + "/" + r.key][r.id];
      c.wall_s.push_back(r.wall_s);
      c.updates.push_back(updates);
      c.value.push_back(r.value);
    }
    b = e;
  }
  return s;
}

StatusOr<ServicesSeries> ReadServicesCsv(const std::string& path) {
  CAMRL_ASSIGN_OR_RETURN(std::string text, ReadCsvFile(path, "services.csv"));
  return ParseServicesCsv(text, path);
}

const std::vector<std::string>& DefaultServiceKeys() {
  static const std::vector<std::string> keys = {"replay/chunks_staged", "replay/size",
                                                "actor/steps_per_s", "learner/updates_per_s"};
  return keys;
}

Status WriteServicesPng(const ServicesSeries& series, const std::vector<std::string>& keys,
                        const std::string& title, const std::string& path) {
  std::vector<PlotPanel> panels;
  for (const std::string& key : keys) {
    auto it = series.by_key.find(key);
    if (it == series.by_key.end()) {
      std::string have;
      int shown = 0;
      for (const auto& kv : series.by_key) {
        if (shown++ == 12) {
          have += ", ...";
          break;
        }
        have += (have.empty() ? "" : ", ") + kv.first;
      }
      return InvalidArgumentError("no rows of '" + key + "' (the file has " +
                                  std::to_string(series.by_key.size()) + ": " + have + ")");
    }
    const std::string role = key.substr(0, key.find('/'));
    PlotPanel panel;
    panel.title = key + (series.has_learner ? " vs learner update" : " vs minutes");
    for (const auto& [id, c] : it->second) {
      PlotCurve curve;
      curve.name = it->second.size() > 1 || role == "actor" ? role + "-" + std::to_string(id) : "";
      if (series.has_learner) {
        curve.x = c.updates;
      } else {
        for (double w : c.wall_s) curve.x.push_back(w / 60.0);
      }
      curve.y = c.value;
      panel.curves.push_back(std::move(curve));
    }
    panels.push_back(std::move(panel));
  }
  return WritePanelsPng(panels, title, path);
}

Status WritePlotPng(const MetricsSeries& s, const std::string& title, const std::string& path) {
  std::vector<PlotPanel> panels;
  panels.push_back({"loss (mean per interval) vs update", {{"", s.update, s.loss, 0xc85000}}, true});
  panels.push_back({"mean Q vs update", {{"", s.update, s.mean_q, 0x008c00}}, false});
  panels.push_back({"eval error vs update (DCS: tilt/pan deg, CCS: position/zoom px)",
                    {{"eval_a", s.eval_update, s.eval_a}, {"eval_b", s.eval_update, s.eval_b}},
                    false});
  const bool has_reward = std::any_of(s.eval_episode_reward.begin(), s.eval_episode_reward.end(),
                                      [](double v) { return std::isfinite(v); });
  if (has_reward) {
    panels.push_back({"greedy episode reward at each evaluation (selection split: val if set, else train) vs update",
                      {{"", s.eval_update, s.eval_episode_reward, 0x008cc8}}, false});
  }
  return WritePanelsPng(panels, title, path);
}

}  // namespace camrl::tb
