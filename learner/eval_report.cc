#include "learner/eval_report.h"

#include <cctype>
#include <cstdio>
#include <tuple>

#include <nlohmann/json.hpp>

namespace camrl::learner {
namespace {

bool IsDcs(env::EnvKind kind) { return kind == env::EnvKind::kDcs; }

std::string Cells(const std::optional<env::EvalResult>& r) {
  if (!r) return " n/a | n/a |";
  char buf[96];
  if (IsDcs(r->kind)) {
    std::snprintf(buf, sizeof buf, " %.2f | %.2f |", r->tilt_error_deg, r->pan_error_deg);
  } else {
    std::snprintf(buf, sizeof buf, " %.2f | %.2f |", r->position_error_px, r->zoom_error_px);
  }
  return buf;
}

nlohmann::ordered_json SplitJson(const std::optional<env::EvalResult>& r) {
  if (!r) return nullptr;
  nlohmann::ordered_json j;
  j["episodes"] = r->episodes;
  if (IsDcs(r->kind)) {
    j["tilt_error_deg"] = r->tilt_error_deg;
    j["pan_error_deg"] = r->pan_error_deg;
  } else {
    j["position_error_px"] = r->position_error_px;
    j["zoom_error_px"] = r->zoom_error_px;
  }
  j["mean_error"] = r->mean_error;
  j["mean_final_error"] = r->mean_final_error;
  j["mean_episode_reward"] = r->mean_episode_reward;
  j["per_person"] = nlohmann::ordered_json::parse(env::EvalGroupsJson(r->kind, r->per_person));
  j["per_region"] = nlohmann::ordered_json::parse(env::EvalGroupsJson(r->kind, r->per_region));
  return j;
}

std::string Pair(double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, " %.2f / %.2f |", a, b);
  return buf;
}

// One split's rows of the per-group table: the learned agent's groups, Stay's beside
// (both evaluations meet the same initial states, so their groups hold the same episodes).
std::string GroupRows(const char* split, const std::optional<env::EvalResult>& stay,
                      const std::optional<env::EvalResult>& learned, bool per_person) {
  if (!stay || !learned) return "";
  const auto& s = per_person ? stay->per_person : stay->per_region;
  const auto& l = per_person ? learned->per_person : learned->per_region;
  std::string out;
  const bool dcs = IsDcs(learned->kind);
  for (std::size_t i = 0; i < l.size() && i < s.size(); ++i) {
    out += "| " + l[i].key + " | " + split + " | " + std::to_string(l[i].episodes) + " |" +
           (dcs ? Pair(s[i].tilt_error_deg, s[i].pan_error_deg) : Pair(s[i].position_error_px, s[i].zoom_error_px)) +
           (dcs ? Pair(l[i].tilt_error_deg, l[i].pan_error_deg) : Pair(l[i].position_error_px, l[i].zoom_error_px)) +
           "\n";
  }
  return out;
}

nlohmann::ordered_json MethodJson(const MethodEval& m) {
  nlohmann::ordered_json j;
  j["method"] = m.method;
  j["train"] = SplitJson(m.train);
  j["test"] = SplitJson(m.test);
  j["val"] = SplitJson(m.val);
  return j;
}

}  // namespace

std::string MethodName(const std::string& algorithm, const std::string& reward) {
  std::string a = algorithm;
  for (char& c : a) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return a + " " + reward;
}

std::string EvalReportMarkdown(const EvalReport& r) {
  const bool dcs = IsDcs(r.kind);
  const char* a = dcs ? "tilt (deg)" : "position (px)";
  const char* b = dcs ? "pan (deg)" : "zoom (px)";
  std::string out;
  const bool val = !r.val_persons.empty();
  out += std::string("Final evaluation, ") + env::EnvKindName(r.kind) + ", checkpoint " +
         r.checkpoint + " (update " + std::to_string(r.best_update) + "); train persons " +
         r.train_persons + (val ? ", validation persons " + r.val_persons + " (model selection)" : "") +
         ", test persons " + r.test_persons + "\n\n";
  out += std::string("| Method | Train ") + a + " | Train " + b +
         (val ? std::string(" | Val ") + a + " | Val " + b : std::string()) + " | Test " + a + " | Test " + b +
         " |\n";
  out += val ? "|---|---:|---:|---:|---:|---:|---:|\n" : "|---|---:|---:|---:|---:|\n";
  for (const MethodEval* m : {&r.stay, &r.learned}) {
    out += "| " + m->method + " |" + Cells(m->train) + (val ? Cells(m->val) : std::string()) + Cells(m->test) + "\n";
  }
  if (!r.test_note.empty()) out += "\nTest split: " + r.test_note + "\n";
  const std::string unit = dcs ? "tilt / pan (deg)" : "position / zoom (px)";
  for (bool per_person : {true, false}) {
    std::string rows;
    for (const auto& [split, stay, learned] :
         {std::tuple{"train", &r.stay.train, &r.learned.train}, std::tuple{"val", &r.stay.val, &r.learned.val},
          std::tuple{"test", &r.stay.test, &r.learned.test}}) {
      rows += GroupRows(split, *stay, *learned, per_person);
    }
    if (rows.empty()) continue;
    out += std::string("\n") + (per_person ? "Per person" : "Per initial pose (|tilt| and |pan| bands, degrees)") +
           ":\n\n| " + (per_person ? "Person" : "Initial pose") + " | Split | Episodes | Stay " + unit + " | " +
           r.learned.method + " " + unit + " |\n|---|---|---:|---:|---:|\n" + rows;
  }
  return out;
}

std::string EvalReportJson(const EvalReport& r) {
  nlohmann::ordered_json j;
  j["env"] = env::EnvKindName(r.kind);
  j["checkpoint"] = r.checkpoint;
  j["best_update"] = r.best_update;
  j["train_persons"] = r.train_persons;
  j["test_persons"] = r.test_persons;
  j["test_note"] = r.test_note;
  j["learned"] = MethodJson(r.learned);
  j["stay"] = MethodJson(r.stay);
  j["val_persons"] = r.val_persons;
  return j.dump(2) + "\n";
}

}  // namespace camrl::learner
