#include "learner/eval_report.h"

#include <cctype>
#include <cstdio>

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
  return j;
}

nlohmann::ordered_json MethodJson(const MethodEval& m) {
  nlohmann::ordered_json j;
  j["method"] = m.method;
  j["train"] = SplitJson(m.train);
  j["test"] = SplitJson(m.test);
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
  out += std::string("Final evaluation, ") + env::EnvKindName(r.kind) + ", checkpoint " +
         r.checkpoint + " (update " + std::to_string(r.best_update) + "); train persons " +
         r.train_persons + ", test persons " + r.test_persons + "\n\n";
  out += std::string("| Method | Train ") + a + " | Train " + b + " | Test " + a + " | Test " + b +
         " |\n";
  out += "|---|---:|---:|---:|---:|\n";
  for (const MethodEval* m : {&r.stay, &r.learned}) {
    out += "| " + m->method + " |" + Cells(m->train) + Cells(m->test) + "\n";
  }
  if (!r.test_note.empty()) out += "\nTest split: " + r.test_note + "\n";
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
  return j.dump(2) + "\n";
}

}  // namespace camrl::learner
