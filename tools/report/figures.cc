#include "tools/report/figures.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "tools/run/run_process.h"
#include "tools/plot/plot.h"

namespace camrl::report {
namespace {

namespace fs = std::filesystem;

const Row* FindRow(const Table& t, const std::string& label) {
  for (const Row& r : t.rows) {
    if (r.label == label && !r.improvement) return &r;
  }
  return nullptr;
}

std::string RunDir(const RunnerOptions& o, const Experiment& e) { return ResultDir(o, e); }

bool Finished(const RunnerOptions& o, const Experiment& e) { return !CurrentResultDir(o, e).empty(); }

// Fig. 2: the evaluation error during training of the plain, clipped and hint rows.
Status RewardFigure(const Table& t, const RunnerOptions& o, const std::string& path, std::string* md,
                    const std::string& sim, const std::string& link) {
  tb::PlotPanel e{"mean final error e of the greedy agent (train split) vs update", {}, false};
  tb::PlotPanel a{t.unit_a + " vs update", {}, false};
  tb::PlotPanel b{t.unit_b + " vs update", {}, false};
  int n = 0;
  for (const char* label : {"DDQN plain", "DDQN clipped", "DDQN hint"}) {
    const Row* r = FindRow(t, label);
    if (r == nullptr || r->runs.empty() || !Finished(o, r->runs[0])) continue;
    auto s = tb::ReadMetricsCsv(RunDir(o, r->runs[0]) + "/metrics.csv");
    if (!s.ok()) return s.status();
    const std::string name = std::string(label).substr(5);  // "plain", ...
    e.curves.push_back({name, s->eval_update, s->eval_final_error});
    a.curves.push_back({name, s->eval_update, s->eval_a});
    b.curves.push_back({name, s->eval_update, s->eval_b});
    ++n;
  }
  if (n == 0) {
    *md += "- Fig. 2 (" + sim + "): no reward row has finished yet\n";
    return Status::Ok();
  }
  CAMRL_RETURN_IF_ERROR(tb::WritePanelsPng({e, a, b}, "Fig. 2 (" + sim + "): error during training per reward", path));
  *md += "- Fig. 2 (" + sim + "), error during training per reward (" + std::to_string(n) + " of 3 rewards): ![](" +
         link + fs::path(path).filename().string() + ")\n";
  return Status::Ok();
}

// Figs. 3-4: mean Q and the greedy episode reward of the hint rows.
Status QFigure(const Table& t, const RunnerOptions& o, const std::vector<std::string>& labels,
               const std::string& path, const std::string& title, std::string* md, const std::string& link) {
  tb::PlotPanel q{"mean Q of the sampled batches vs update", {}, false};
  tb::PlotPanel r{"greedy episode reward at each evaluation (train split, 500 episodes) vs update", {}, false};
  int n = 0;
  for (const std::string& label : labels) {
    const Row* row = FindRow(t, label);
    if (row == nullptr) continue;
    // One run per seed: a row's further rounds of the same seeds (Row::repeats) are left out.
    const std::size_t first_round = row->runs.size() / static_cast<std::size_t>(std::max(1, row->repeats));
    for (std::size_t i = 0; i < first_round; ++i) {
      const Experiment& e = row->runs[i];
      if (!Finished(o, e)) continue;
      auto s = tb::ReadMetricsCsv(RunDir(o, e) + "/metrics.csv");
      if (!s.ok()) return s.status();
      q.curves.push_back({e.id, s->update, s->mean_q});
      r.curves.push_back({e.id, s->eval_update, s->eval_episode_reward});
      ++n;
    }
  }
  if (n == 0) {
    *md += "- " + title + ": no hint run has finished yet\n";
    return Status::Ok();
  }
  CAMRL_RETURN_IF_ERROR(tb::WritePanelsPng({q, r}, title, path));
  *md += "- " + title + " (" + std::to_string(n) + " runs): ![](" + link + fs::path(path).filename().string() + ")\n";
  return Status::Ok();
}

// The PNGs a `camrl render` left in `dir`, sorted, as Markdown image links.
std::string ImageLinks(const std::string& dir, const std::string& link) {
  std::vector<std::string> pngs;
  std::error_code ec;
  for (const auto& f : fs::directory_iterator(dir, ec)) {
    if (f.path().extension() == ".png") pngs.push_back(f.path().filename().string());
  }
  std::sort(pngs.begin(), pngs.end());
  std::string md;
  for (const std::string& p : pngs) md += " ![](" + link + fs::path(dir).filename().string() + "/" + p + ")";
  return md;
}

// Names, in `dir`, the run whose checkpoint the PNGs there were drawn from, so that a
// checkout holding only the archived results keeps linking them and never links another
// run's drawing.
constexpr char kSourceFile[] = "source.txt";

std::string DrawnFrom(const std::string& dir) {
  std::ifstream in(fs::path(dir) / kSourceFile);
  std::string id;
  std::getline(in, id);
  return id;
}

// Figs. 5-7: `camrl render` of a row's first finished seed.
Status ControlFigure(const Table& t, const RunnerOptions& o, const std::string& label, const std::string& env,
                     const std::string& dir, const std::string& title, std::string* md, const std::string& link) {
  const Row* row = FindRow(t, label);
  if (row == nullptr || row->runs.empty() || !Finished(o, row->runs[0])) {
    *md += "- " + title + ": the run has not finished yet\n";
    return Status::Ok();
  }
  const Experiment& e = row->runs[0];
  const std::string ckpt = RunDir(o, e) + "/best.ckpt";
  if (!fs::exists(ckpt)) {
    const std::string images = DrawnFrom(dir) == e.id ? ImageLinks(dir, link) : "";
    if (!images.empty()) {
      *md += "- " + title + " (drawn earlier from " + e.id + "'s best.ckpt, which is not on this machine):" + images +
             "\n";
    } else {
      *md += "- " + title + ": " + ckpt + " is not on this machine (only the archived results are); re-run the "
             "experiment to draw it\n";
    }
    return Status::Ok();
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  fs::remove(fs::path(dir) / kSourceFile, ec);  // what is drawn next is not the old run's
  const std::string log = dir + "/render.log";
  cli::ChildOptions co;
  co.log_path = log;
  CAMRL_ASSIGN_OR_RETURN(auto child,
                         cli::ChildProcess::Start({o.exe, "render", "--checkpoint", ckpt, "--env", env, "--episodes",
                                                   "3", "--out", dir, "--data", o.data_dir, "--split", "train"},
                                                  co));
  child->WaitFor(std::chrono::minutes(10));
  if (!child->succeeded()) {
    child->Stop(std::chrono::seconds(2));
    *md += "- " + title + ": `camrl render` " + child->DescribeExit() + " (see " + log + ")\n";
    return Status::Ok();
  }
  std::ofstream(fs::path(dir) / kSourceFile, std::ios::trunc) << e.id << "\n";
  *md += "- " + title + " (`camrl render --checkpoint " + ckpt + " --env " + env + "`):" + ImageLinks(dir, link) + "\n";
  return Status::Ok();
}

}  // namespace

StatusOr<std::string> WriteFigures(const Table& t, const RunnerOptions& o, const std::string& figures_dir,
                                   const std::string& link) {
  std::error_code ec;
  fs::create_directories(figures_dir, ec);
  if (ec) return InternalError(figures_dir + ": cannot create: " + ec.message());
  std::string md;
  const fs::path d(figures_dir);
  if (t.target == "table4") {
    CAMRL_RETURN_IF_ERROR(RewardFigure(t, o, (d / "fig2_dcs.png").string(), &md, "DCS", link));
    CAMRL_RETURN_IF_ERROR(QFigure(t, o, {"DDQN hint"}, (d / "fig3_dcs_q_reward.png").string(),
                                  "Fig. 3 (DCS, DDQN hint): mean Q and episode reward during training", &md, link));
    CAMRL_RETURN_IF_ERROR(ControlFigure(t, o, "DDQN hint", "dcs", (d / "fig5_dcs").string(),
                                        "Fig. 5 (DCS control sequences, DDQN hint)", &md, link));
  } else if (t.target == "table5") {
    CAMRL_RETURN_IF_ERROR(RewardFigure(t, o, (d / "fig2_ccs.png").string(), &md, "CCS", link));
    CAMRL_RETURN_IF_ERROR(QFigure(t, o, {"DDQN hint", kDdpgAuthorsCodeRow}, (d / "fig4_ccs_q_reward.png").string(),
                                  "Fig. 4 (CCS, DDQN hint and DDPG hint with the authors' code): mean Q and "
                                  "episode reward during training",
                                  &md, link));
    CAMRL_RETURN_IF_ERROR(ControlFigure(t, o, "DDQN hint", "ccs", (d / "fig6_ccs_ddqn").string(),
                                        "Fig. 6 (CCS control sequences, DDQN hint)", &md, link));
    CAMRL_RETURN_IF_ERROR(ControlFigure(t, o, kDdpgAuthorsCodeRow, "ccs-cont", (d / "fig7_ccs_ddpg").string(),
                                        "Fig. 7 (CCS control sequences, DDPG hint with the authors' code)", &md,
                                        link));
  }
  return md;
}

}  // namespace camrl::report
