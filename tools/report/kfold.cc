#include "tools/report/kfold.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "common/config/config.h"
#include "common/data/dataset.h"

namespace camrl::report {
namespace {

std::string Cell(const SplitResult& s) {
  if (!s.present) return " n/a |";
  char buf[64];
  std::snprintf(buf, sizeof buf, " %.2f / %.2f |", s.value.a, s.value.b);
  return buf;
}

std::string SpreadCell(const Spread& s, double Spread::*field) {
  if (s.n == 0) return " n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, " %.2f", s.*field);
  return buf;
}

nlohmann::ordered_json PairJson(const SplitResult& s) {
  if (!s.present) return nullptr;
  return nlohmann::ordered_json::array({s.value.a, s.value.b});
}

nlohmann::ordered_json SpreadJson(const Spread& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"max", s.max}};
}

// The spreads of the six figures over the finished runs: val a, val b, train a, train b,
// test a, test b.
std::vector<Spread> Summaries(const std::vector<Result>& results) {
  std::vector<std::vector<double>> v(6);
  for (const Result& r : results) {
    if (!r.finished) continue;
    const SplitResult* splits[3] = {&r.val, &r.train, &r.test};
    for (int k = 0; k < 3; ++k) {
      if (!splits[k]->present) continue;
      v[2 * k].push_back(splits[k]->value.a);
      v[2 * k + 1].push_back(splits[k]->value.b);
    }
  }
  std::vector<Spread> out;
  for (const auto& values : v) out.push_back(SpreadOf(values));
  return out;
}

}  // namespace

StatusOr<std::vector<std::vector<int>>> PersonFolds(std::vector<int> persons, int folds) {
  std::sort(persons.begin(), persons.end());
  const int n = static_cast<int>(persons.size());
  if (folds < 2 || folds > n) {
    return InvalidArgumentError("--folds " + std::to_string(folds) + ": must be 2.." + std::to_string(n) +
                                " for the " + std::to_string(n) + " train persons " + data::FormatPersonList(persons));
  }
  std::vector<std::vector<int>> out;
  int next = 0;
  for (int k = 0; k < folds; ++k) {
    const int size = n / folds + (k < n % folds ? 1 : 0);
    out.emplace_back(persons.begin() + next, persons.begin() + next + size);
    next += size;
  }
  return out;
}

StatusOr<std::vector<FoldRun>> FoldExperiments(const ExperimentConfig& config, const std::string& base_label,
                                               int folds, int seeds) {
  if (config.data().val_persons_size() > 0) {
    return InvalidArgumentError("data.val_persons is set in " + base_label +
                                "; k-fold chooses the validation persons itself, from data.train_persons");
  }
  if (seeds < 1) return InvalidArgumentError("--seeds must be >= 1");
  const std::vector<int> train = config::TrainPersons(config);
  CAMRL_ASSIGN_OR_RETURN(std::vector<std::vector<int>> cut, PersonFolds(train, folds));
  std::vector<FoldRun> runs;
  for (int seed = 1; seed <= seeds; ++seed) {
    for (int k = 0; k < folds; ++k) {
      FoldRun run;
      run.fold = k + 1;
      run.seed = seed;
      run.val_persons = cut[k];
      Experiment& e = run.experiment;
      e.id = config.name() + "-fold" + std::to_string(k + 1) + "-s" + std::to_string(seed);
      e.base = base_label;
      e.patch = SeedPatch(seed);
      e.config = config;
      CAMRL_RETURN_IF_ERROR(ApplyPatch(e.patch, &e.config));
      e.config.set_name(e.id);
      DataConfig* d = e.config.mutable_data();
      d->clear_train_persons();
      d->clear_val_persons();
      for (int j = 0; j < folds; ++j) {
        for (int p : cut[j]) (j == k ? d->add_val_persons(p) : d->add_train_persons(p));
      }
      CAMRL_RETURN_IF_ERROR(config::Validate(e.config, /*require_data=*/false).WithContext("fold " + std::to_string(k + 1)));
      runs.push_back(std::move(run));
    }
  }
  return runs;
}

Spread SpreadOf(const std::vector<double>& values) {
  Spread s;
  s.n = static_cast<int>(values.size());
  if (s.n == 0) return s;
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  for (double v : values) s.mean += v;
  s.mean /= s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

std::string KfoldMarkdown(const std::vector<FoldRun>& runs, const std::vector<Result>& results,
                          const std::string& unit_a, const std::string& unit_b, const std::string& header) {
  const std::string pair = unit_a + " / " + unit_b;
  std::string md = header;
  md += "| Run | Fold | Seed | Held-out (val) persons | Val " + pair + " | Train " + pair + " | Test " + pair +
        " | Best update | Wall time |\n|---|---:|---:|---|---:|---:|---:|---:|---:|\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const FoldRun& f = runs[i];
    const Result& r = results[i];
    md += "| " + f.experiment.id + " | " + std::to_string(f.fold) + " | " + std::to_string(f.seed) + " | " +
          data::FormatPersonList(f.val_persons) + " |";
    if (!r.finished) {
      md += " not run yet | | | | |\n";
      continue;
    }
    char tail[64];
    std::snprintf(tail, sizeof tail, " %lld | %.0f s |\n", r.best_update, r.wall_s);
    md += Cell(r.val) + Cell(r.train) + Cell(r.test) + tail;
  }
  const std::vector<Spread> s = Summaries(results);
  md += "\nOver the finished runs (n = " + std::to_string(s[0].n) + " of " + std::to_string(runs.size()) +
        "; std is the sample standard deviation):\n\n| Figure | Mean | Std | Min | Max |\n|---|---:|---:|---:|---:|\n";
  const char* names[6] = {"Val ", "Val ", "Train ", "Train ", "Test ", "Test "};
  for (int k = 0; k < 6; ++k) {
    if (s[k].n == 0) continue;
    md += "| " + std::string(names[k]) + (k % 2 == 0 ? unit_a : unit_b) + " |" + SpreadCell(s[k], &Spread::mean) +
          " |" + SpreadCell(s[k], &Spread::std) + " |" + SpreadCell(s[k], &Spread::min) + " |" +
          SpreadCell(s[k], &Spread::max) + " |\n";
  }
  return md;
}

std::string KfoldJson(const std::vector<FoldRun>& runs, const std::vector<Result>& results) {
  nlohmann::ordered_json j;
  j["runs"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Result& r = results[i];
    nlohmann::ordered_json o;
    o["id"] = runs[i].experiment.id;
    o["fold"] = runs[i].fold;
    o["seed"] = runs[i].seed;
    o["val_persons"] = data::FormatPersonList(runs[i].val_persons);
    o["finished"] = r.finished;
    o["val"] = r.finished ? PairJson(r.val) : nullptr;
    o["train"] = r.finished ? PairJson(r.train) : nullptr;
    o["test"] = r.finished ? PairJson(r.test) : nullptr;
    o["best_update"] = r.best_update;
    j["runs"].push_back(o);
  }
  const std::vector<Spread> s = Summaries(results);
  const char* keys[6] = {"val_a", "val_b", "train_a", "train_b", "test_a", "test_b"};
  for (int k = 0; k < 6; ++k) j["summary"][keys[k]] = SpreadJson(s[k]);
  return j.dump(2) + "\n";
}

}  // namespace camrl::report
