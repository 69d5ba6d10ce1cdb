#include "tools/report/report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tools/run/run_process.h"

namespace camrl::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadFile(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

StatusOr<SplitResult> SplitFromJson(const json& j, const std::string& source) {
  SplitResult s;
  if (j.is_null()) return s;
  if (!j.is_object()) return InvalidArgumentError(source + ": split is not an object");
  auto num = [&](const char* k, double* v) -> bool {
    auto it = j.find(k);
    if (it == j.end() || !it->is_number()) return false;
    *v = it->get<double>();
    return true;
  };
  const bool dcs = num("tilt_error_deg", &s.value.a) && num("pan_error_deg", &s.value.b);
  const bool ccs = !dcs && num("position_error_px", &s.value.a) && num("zoom_error_px", &s.value.b);
  if (!dcs && !ccs) {
    return InvalidArgumentError(source + ": no tilt_error_deg/pan_error_deg or position_error_px/zoom_error_px");
  }
  num("mean_final_error", &s.mean_final_error);
  num("mean_episode_reward", &s.mean_episode_reward);
  s.present = true;
  return s;
}

std::string Hms(double s) {
  const long t = static_cast<long>(s + 0.5);
  char b[32];
  if (t >= 3600) {
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  } else if (t >= 60) {
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  } else {
    std::snprintf(b, sizeof b, "%lds", t);
  }
  return b;
}

std::string F2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string PairCell(const Pair& p) { return p.present() ? F2(p.a) + " / " + F2(p.b) : ""; }

struct Agg {
  int n = 0;
  double ma = 0, mb = 0, sa = 0, sb = 0;  // mean and sample standard deviation
};

Agg Aggregate(const std::vector<Pair>& v) {
  Agg g;
  g.n = static_cast<int>(v.size());
  if (g.n == 0) return g;
  for (const Pair& p : v) g.ma += p.a, g.mb += p.b;
  g.ma /= g.n;
  g.mb /= g.n;
  if (g.n > 1) {
    for (const Pair& p : v) g.sa += (p.a - g.ma) * (p.a - g.ma), g.sb += (p.b - g.mb) * (p.b - g.mb);
    g.sa = std::sqrt(g.sa / (g.n - 1));
    g.sb = std::sqrt(g.sb / (g.n - 1));
  }
  return g;
}

std::string AggCell(const Agg& g) {
  if (g.n == 0) return "";
  if (g.n == 1) return F2(g.ma) + " / " + F2(g.mb);
  return F2(g.ma) + " ± " + F2(g.sa) + " / " + F2(g.mb) + " ± " + F2(g.sb);
}

std::string BaselineKey(const Row& r) {
  return (r.kind == RowKind::kStay ? "stay-" : "pose-regression-") + r.env_kind;
}

// What a row measured: per-seed pairs of the finished runs of each split.
struct RowOutcome {
  std::vector<Pair> train, test;
  int finished = 0, planned = 0;
  double wall_s = 0;
  std::vector<std::string> walls;
};

RowOutcome Outcome(const Row& row, const std::map<std::string, Result>& results) {
  RowOutcome o;
  auto add = [&](const Result& r) {
    o.wall_s += r.wall_s;
    if (!r.finished) return;
    ++o.finished;
    o.walls.push_back(Hms(r.wall_s));
    if (r.train.present) o.train.push_back(r.train.value);
    if (r.test.present) o.test.push_back(r.test.value);
  };
  if (row.kind == RowKind::kRun) {
    o.planned = static_cast<int>(row.runs.size());
    for (const Experiment& e : row.runs) {
      auto it = results.find(e.id);
      if (it != results.end()) add(it->second);
    }
  } else {
    o.planned = 1;
    auto it = results.find(BaselineKey(row));
    if (it != results.end()) add(it->second);
  }
  return o;
}

double Score(const Agg& g) { return g.ma + g.mb; }

// Findings of a one-parameter sweep (Tables 2, 3): camrl's ranking beside the paper's, the
// paper's choice against camrl's best, and how flat the top is, so a best that differs from
// the paper's says whether the difference is larger than what one seed per row resolves.
// Rows within kPlateau (15%) of the best are named as a plateau; with one seed their order is
// reported as unresolved. With seeds, the gap from the paper's choice to the best counts as
// seed noise below 2 standard errors of the difference of the two means.
std::string SweepFindings(const std::vector<std::pair<const Row*, RowOutcome>>& outcomes,
                          const std::string& paper_choice, const std::string& what,
                          const std::string& seeds_flag) {
  struct Ranked {
    const Row* row;
    double camrl, paper;
    int seeds;
    double var_of_mean;  // sample variance of the per-seed sums / seeds (0 with one seed)
  };
  std::vector<Ranked> v;
  int missing = 0;
  for (const auto& [r, o] : outcomes) {
    if (r->improvement || r->kind != RowKind::kRun) continue;
    const Agg g = Aggregate(o.train);
    if (g.n == 0) {
      ++missing;
      continue;
    }
    double var = 0;
    for (const Pair& p : o.train) var += std::pow(p.a + p.b - Score(g), 2);
    var = g.n > 1 ? var / (g.n - 1) / g.n : 0;
    v.push_back({r, Score(g), r->paper_train.present() ? r->paper_train.a + r->paper_train.b : NAN, g.n, var});
  }
  if (v.empty()) return "- Best " + what + " on the train split: no row has run yet\n";
  auto ranking = [&](bool paper) {
    std::vector<Ranked> r = v;
    std::stable_sort(r.begin(), r.end(), [&](const Ranked& x, const Ranked& y) {
      return paper ? x.paper < y.paper : x.camrl < y.camrl;
    });
    std::string out;
    for (const Ranked& x : r) out += (out.empty() ? "" : " < ") + x.row->label + " (" + F2(paper ? x.paper : x.camrl) + ")";
    return out;
  };
  const Ranked best = *std::min_element(v.begin(), v.end(), [](const Ranked& x, const Ranked& y) { return x.camrl < y.camrl; });
  std::ostringstream md;
  md << "- Best " << what << " on the train split: " << best.row->label << " (" << F2(best.camrl) << ")";
  if (missing > 0) md << "; " << missing << " rows not run yet";
  md << "; the paper's choice is " << paper_choice;
  std::string gap;
  for (const Ranked& x : v) {
    if (x.row->label == paper_choice && x.row != best.row) {
      md << ", which camrl scores " << F2(x.camrl) << " (" << F2(100.0 * (x.camrl / best.camrl - 1.0)) << "% above the best)";
      const double se = std::sqrt(x.var_of_mean + best.var_of_mean);
      if (x.seeds > 1 && best.seeds > 1 && se > 0) {
        const double k = (x.camrl - best.camrl) / se;
        gap = "- The gap from " + paper_choice + " to the best, " + F2(x.camrl - best.camrl) + ", is " + F2(k) +
              " standard errors over seeds (" + F2(se) + "): " +
              (k < 2 ? "within seed noise, so camrl does not contradict the paper's choice."
                     : "larger than seed noise, so camrl's best differs from the paper's.") +
              "\n";
      }
    }
  }
  md << ".\n" << gap;
  md << "- Ranking, sum of the two train errors: camrl " << ranking(false) << "; the paper " << ranking(true) << ".\n";
  constexpr double kPlateau = 0.15;
  std::string flat;
  int flat_n = 0, min_seeds = v.front().seeds;
  for (const Ranked& x : v) {
    min_seeds = std::min(min_seeds, x.seeds);
    if (x.camrl <= best.camrl * (1.0 + kPlateau)) flat += (flat.empty() ? "" : ", ") + x.row->label, ++flat_n;
  }
  if (flat_n > 1) {
    md << "- " << flat_n << " rows lie within " << static_cast<int>(kPlateau * 100) << "% of the best: " << flat
       << ". " << (min_seeds == 1 ? "With one seed per row, their order inside that plateau is not resolved; "
                                    "run more seeds (`" + seeds_flag + " 3`) before reading a best out of it."
                                  : "Compare their gaps with the spread over seeds in the table above.")
       << "\n";
  }
  return md.str();
}

}  // namespace

std::string PersonsLabel(const std::vector<int>& persons) {
  if (persons.empty()) return "none";
  std::vector<int> p = persons;
  std::sort(p.begin(), p.end());
  char b[16];
  bool contiguous = true;
  for (std::size_t i = 1; i < p.size(); ++i) contiguous = contiguous && p[i] == p[i - 1] + 1;
  if (contiguous && p.size() > 1) {
    std::snprintf(b, sizeof b, "%02d-%02d", p.front(), p.back());
    return b;
  }
  std::string out;
  for (int x : p) {
    std::snprintf(b, sizeof b, "%02d", x);
    out += (out.empty() ? "" : ",") + std::string(b);
  }
  return out;
}

StatusOr<SplitResult> ParseSplit(const std::string& text, const std::string& source) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return InvalidArgumentError(source + ": not valid JSON");
  return SplitFromJson(j, source);
}

StatusOr<Result> ReadRunResult(const std::string& run_dir) {
  Result r;
  const RunRecord rec = ReadRecord(run_dir);
  r.wall_s = rec.wall_s;
  r.attempts = rec.attempts;
  r.note = rec.last_error;
  bool ok = false;
  const std::string path = run_dir + "/eval.json";
  const std::string text = ReadFile(path, &ok);
  if (!ok) return r;
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return InvalidArgumentError(path + ": not a JSON object");
  auto learned = j.find("learned");
  if (learned == j.end() || !learned->is_object()) return InvalidArgumentError(path + ": no 'learned' object");
  CAMRL_ASSIGN_OR_RETURN(r.train, SplitFromJson(learned->value("train", json()), path + " learned.train"));
  CAMRL_ASSIGN_OR_RETURN(r.test, SplitFromJson(learned->value("test", json()), path + " learned.test"));
  CAMRL_ASSIGN_OR_RETURN(r.val, SplitFromJson(learned->value("val", json()), path + " learned.val"));
  r.best_update = j.value("best_update", -1LL);
  r.note = j.value("test_note", std::string());
  r.finished = rec.finished && r.train.present;
  return r;
}

Status RunBaselines(const std::vector<Table>& tables, const RunnerOptions& o, const ReportContext& ctx,
                    bool compute, std::map<std::string, Result>* results) {
  const fs::path dir = fs::path(o.runs_dir) / "baselines";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return InternalError(dir.string() + ": cannot create: " + ec.message());
  auto run_child = [&](const std::vector<std::string>& args, const std::string& log) -> StatusOr<std::string> {
    std::vector<std::string> argv = {o.exe};
    argv.insert(argv.end(), args.begin(), args.end());
    cli::ChildOptions co;
    co.log_path = log;
    CAMRL_ASSIGN_OR_RETURN(auto child, cli::ChildProcess::Start(argv, co));
    while (!child->WaitFor(std::chrono::milliseconds(500))) {
      if (o.stop != nullptr && o.stop->load() != 0) {
        child->Stop(std::chrono::seconds(5));
        return CancelledError("stopped during " + args[0]);
      }
    }
    if (!child->succeeded()) {
      return InternalError("`camrl " + args[0] + "` " + child->DescribeExit() + "; see " + log + ":\n" +
                           cli::TailOfFile(log, 5));
    }
    bool ok = false;
    std::string text = ReadFile(log, &ok);
    while (!text.empty() && text.back() == '\n') text.pop_back();
    const std::size_t nl = text.rfind('\n');
    return nl == std::string::npos ? text : text.substr(nl + 1);
  };
  for (const Table& t : tables) {
    for (const Row& row : t.rows) {
      if (row.kind == RowKind::kRun) continue;
      const std::string key = BaselineKey(row);
      if (results->count(key) != 0) continue;
      const fs::path cache = dir / (key + ".json");
      Result r;
      bool ok = false;
      const std::string cached = ReadFile(cache.string(), &ok);
      json j = ok ? json::parse(cached, nullptr, false) : json();
      if (j.is_object() && j.value("finished", false)) {
        CAMRL_ASSIGN_OR_RETURN(r.train, SplitFromJson(j.value("train", json()), cache.string()));
        CAMRL_ASSIGN_OR_RETURN(r.test, SplitFromJson(j.value("test", json()), cache.string()));
        r.wall_s = j.value("wall_s", 0.0);
        r.finished = true;
        r.attempts = 1;
        (*results)[key] = r;
        continue;
      }
      if (!compute) continue;
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<std::string> agent = {"--agent", "stay"};
      if (row.kind == RowKind::kPoseRegression) {
        const std::string ckpt = (dir / (key + ".ckpt")).string();
        std::fprintf(o.out, "reproduce: training the pose-regression baseline (%s)\n", ckpt.c_str());
        std::fflush(o.out);
        CAMRL_ASSIGN_OR_RETURN(std::string ignored,
                               run_child({"train-pose", "--data", o.data_dir, "--persons", ctx.train_persons,
                                          "--out", ckpt, "--epochs", std::to_string(ctx.pose_epochs)},
                                         (dir / (key + "-train.log")).string()));
        (void)ignored;
        agent = {"--agent", "pose-regression", "--checkpoint", ckpt};
      }
      for (const char* split : {"train", "test"}) {
        const bool is_test = std::string(split) == "test";
        if (is_test && !ctx.test_present) continue;
        std::vector<std::string> args = {"eval", "--env", row.env_kind, "--split", split, "--data", o.data_dir,
                                          std::string("--persons-") + split,
                                          is_test ? ctx.test_persons : ctx.train_persons, "--json"};
        args.insert(args.end(), agent.begin(), agent.end());
        CAMRL_ASSIGN_OR_RETURN(std::string line,
                               run_child(args, (dir / (key + "-" + split + ".log")).string()));
        CAMRL_ASSIGN_OR_RETURN(SplitResult s, ParseSplit(line, key + " " + split));
        (is_test ? r.test : r.train) = s;
      }
      r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      r.finished = true;
      r.attempts = 1;
      // Cached in the same keys the parser reads (DCS or CCS names by env).
      const bool dcs = row.env_kind == "dcs";
      auto out_split = [&](const SplitResult& s) -> json {
        if (!s.present) return json();
        json x = {{"mean_final_error", s.mean_final_error}, {"mean_episode_reward", s.mean_episode_reward}};
        x[dcs ? "tilt_error_deg" : "position_error_px"] = s.value.a;
        x[dcs ? "pan_error_deg" : "zoom_error_px"] = s.value.b;
        return x;
      };
      json out = {{"finished", true}, {"wall_s", r.wall_s}, {"train", out_split(r.train)}, {"test", out_split(r.test)}};
      std::ofstream f(cache, std::ios::trunc);
      f << out.dump(2) << "\n";
      std::fprintf(o.out, "reproduce: %s: train %s%s (%s)\n", key.c_str(), PairCell(r.train.value).c_str(),
                   r.test.present ? (", test " + PairCell(r.test.value)).c_str() : "", Hms(r.wall_s).c_str());
      std::fflush(o.out);
      (*results)[key] = r;
    }
  }
  return Status::Ok();
}

std::string TableMarkdown(const Table& t, const std::map<std::string, Result>& results, const ReportContext& ctx) {
  std::ostringstream md;
  md << "# " << t.title << "\n\n";
  if (ctx.max_updates > 0) {
    md << "**Smoke run, not the paper's budget: every run was capped at " << ctx.max_updates
       << " updates (`--max-updates`)";
    if (ctx.pose_epochs != 100) md << " and the pose regressor trained " << ctx.pose_epochs << " epochs";
    md << ". The protocol below is what an uncapped run does; these figures only show that the "
          "pipeline works.**\n\n";
  }
  md << "Generated by `" << ctx.command << "` on `" << ctx.data_dir << "`. " << t.protocol << "\n\n";
  md << "Splits: train = persons " << ctx.train_persons << "; test = persons " << ctx.test_persons;
  if (!ctx.test_present) {
    md << ": **absent from the data directory**, so camrl has no test rows here (the paper's "
          "test rows are shown for reference; run on a directory that holds persons "
       << ctx.test_persons << ", e.g. `camrl dataset synth --out DIR`, to get them).";
  }
  md << " Model selection looks at the train split only.\n\n";
  md << "Values: " << t.unit_a << " / " << t.unit_b
     << ", lower is better; `±` is the sample standard deviation over seeds.\n\n";
  md << "| Method | Paper train | camrl train | Paper test | camrl test | runs | wall-clock |\n";
  md << "|---|---|---|---|---|---|---|\n";
  std::vector<std::pair<const Row*, RowOutcome>> outcomes;
  for (const Row& row : t.rows) {
    RowOutcome o = Outcome(row, results);
    const Agg tr = Aggregate(o.train), te = Aggregate(o.test);
    std::string label = row.label + (row.improvement ? " (beyond the paper)" : "");
    std::string camrl_train = o.finished == 0 ? "not run yet" : AggCell(tr);
    std::string camrl_test = !ctx.test_present ? "absent" : (o.finished == 0 ? "not run yet" : AggCell(te));
    std::string walls;
    for (const std::string& w : o.walls) walls += (walls.empty() ? "" : ", ") + w;
    md << "| " << label << " | " << PairCell(row.paper_train) << " | " << camrl_train << " | "
       << PairCell(row.paper_test) << " | " << camrl_test << " | " << o.finished << "/" << o.planned << " | "
       << (walls.empty() ? "-" : walls) << " |\n";
    outcomes.emplace_back(&row, std::move(o));
  }
  // The paper's findings, checked on camrl's rows (train split; test too when present).
  md << "\n## Findings\n\n";
  auto find = [&](const std::string& label) -> const RowOutcome* {
    for (auto& [r, o] : outcomes) {
      if (r->label == label && !r->improvement) return &o;
    }
    return nullptr;
  };
  auto agg = [&](const std::string& label, bool test) -> Agg {
    const RowOutcome* o = find(label);
    return o == nullptr ? Agg{} : Aggregate(test ? o->test : o->train);
  };
  auto order_check = [&](const std::vector<std::string>& labels, bool test) {
    std::vector<Agg> a;
    for (const std::string& l : labels) a.push_back(agg(l, test));
    for (const Agg& g : a) {
      if (g.n == 0) return std::string("not all rows have run yet");
    }
    bool holds = true;
    std::string chain;
    for (std::size_t i = 0; i < a.size(); ++i) {
      chain += (i ? " > " : "") + labels[i] + " (" + F2(Score(a[i])) + ")";
      if (i > 0) holds = holds && Score(a[i]) < Score(a[i - 1]);
    }
    return std::string(holds ? "holds" : "does NOT hold") + ": " + chain + " (sum of the two errors)";
  };
  auto best_of = [&](bool test) {
    const Row* best = nullptr;
    double s = INFINITY;
    int missing = 0;
    for (auto& [r, o] : outcomes) {
      if (r->improvement || r->kind != RowKind::kRun) continue;
      const Agg g = Aggregate(test ? o.test : o.train);
      if (g.n == 0) {
        ++missing;
        continue;
      }
      if (Score(g) < s) s = Score(g), best = r;
    }
    std::string out = best == nullptr ? "no row has run yet" : best->label + " (" + F2(s) + ")";
    if (missing > 0 && best != nullptr) out += "; " + std::to_string(missing) + " rows not run yet";
    return out;
  };
  auto meets = [&](const std::string& label) {
    const Row* row = nullptr;
    for (auto& [r, o] : outcomes) {
      if (r->label == label && !r->improvement) row = r;
    }
    const Agg g = agg(label, false);
    if (row == nullptr || g.n == 0) return "- " + label + " vs the paper's train row: not run yet\n";
    const bool ok = g.ma <= row->paper_train.a && g.mb <= row->paper_train.b;
    const std::string count =
        row->repeats > 1 && g.n == static_cast<int>(row->runs.size())
            ? std::to_string(g.n / row->repeats) + " seeds x " + std::to_string(row->repeats) + " runs"
            : std::to_string(g.n) + (row->repeats > 1 ? " run" : " seed") + (g.n == 1 ? "" : "s");
    return "- " + label + " train " + F2(g.ma) + " / " + F2(g.mb) + " (" + count +
           ") vs the paper's " + PairCell(row->paper_train) + ": " +
           (ok ? "at least as good" : "WORSE") + "\n";
  };
  if (t.target == "table2") {
    md << SweepFindings(outcomes, "e_thres = 0.2", "e_thres", "--table2-seeds");
  } else if (t.target == "table3") {
    md << SweepFindings(outcomes, "a_p = 0.5, a_r = 0.2", "(a_p, a_r)", "--table3-seeds");
  } else if (t.target == "table4" || t.target == "table5") {
    md << "- Plain worse than clipped worse than hint (train): "
       << order_check({"DDQN plain", "DDQN clipped", "DDQN hint"}, false) << "\n";
    if (ctx.test_present) {
      md << "- The same on the test split: " << order_check({"DDQN plain", "DDQN clipped", "DDQN hint"}, true) << "\n";
    }
    if (t.target == "table5") {
      // Every faithful DDPG row (the paper's text and the authors' code differ; each reading
      // is checked, none is picked).
      std::vector<std::string> ddpg;
      for (auto& [r, o] : outcomes) {
        if (!r->improvement && r->kind == RowKind::kRun && r->label.rfind("DDPG hint", 0) == 0)
          ddpg.push_back(r->label);
      }
      for (const std::string& l : ddpg) {
        md << "- DDPG better than DDQN (hint, train), row \"" << l
           << "\": " << order_check({"DDQN hint", l}, false) << "\n";
      }
      md << meets("DDQN hint");
      for (const std::string& l : ddpg) md << meets(l);
    } else {
      md << meets("DDQN hint");
    }
  } else if (t.target == "table6") {
    md << "- Best regularisation on the train split: " << best_of(false) << "\n";
    if (ctx.test_present) {
      md << "- Best on the test split: " << best_of(true) << "; the paper's best is batch norm.\n";
    } else {
      md << "- The paper ranks these on the test split only (regularisation is about generalising to "
            "unseen persons), which this data directory does not hold: the train ranking above does not "
            "test the paper's finding.\n";
    }
  }
  // Every run, for the record.
  md << "\n## Runs\n\n| run | config | finished | attempts | wall-clock | best update | train | test |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const Row& row : t.rows) {
    for (const Experiment& e : row.runs) {
      auto it = results.find(e.id);
      const Result r = it == results.end() ? Result{} : it->second;
      md << "| " << e.id << " | `" << e.base << "`" << (e.patch.find_first_not_of(' ') == std::string::npos ? "" : " + `" + e.patch + "`")
         << " | " << (r.finished ? "yes" : "no") << " | " << r.attempts << " | " << Hms(r.wall_s) << " | "
         << (r.best_update >= 0 ? std::to_string(r.best_update) : "-") << " | " << PairCell(r.train.value) << " | "
         << (r.test.present ? PairCell(r.test.value) : "-") << " |\n";
    }
  }
  return md.str();
}

}  // namespace camrl::report
