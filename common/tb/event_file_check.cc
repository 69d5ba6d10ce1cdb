#include "common/tb/event_file_check.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/tb/tb_writer.h"
#include "idl/tb_event.pb.h"

namespace camrl::tb {
namespace {

namespace fs = std::filesystem;

// A cursor over protobuf wire bytes; every read fails (false) rather than run past the end.
class WireReader {
 public:
  explicit WireReader(const std::string& bytes) : p_(bytes.data()), end_(bytes.data() + bytes.size()) {}
  bool done() const { return p_ == end_; }
  bool Varint(std::uint64_t* v) {
    *v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ == end_) return false;
      const auto b = static_cast<unsigned char>(*p_++);
      *v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
      if ((b & 0x80) == 0) return true;
    }
    return false;
  }
  bool Bytes(std::size_t n, std::string* out) {
    if (static_cast<std::size_t>(end_ - p_) < n) return false;
    if (out != nullptr) out->assign(p_, n);
    p_ += n;
    return true;
  }
  bool LengthDelimited(std::string* out) {
    std::uint64_t n;
    return Varint(&n) && Bytes(n, out);
  }
  // Skips one field's payload of `wire_type`.
  bool Skip(int wire_type) {
    std::uint64_t v;
    switch (wire_type) {
      case 0: return Varint(&v);
      case 1: return Bytes(8, nullptr);
      case 2: return LengthDelimited(nullptr);
      case 5: return Bytes(4, nullptr);
      default: return false;  // groups (3, 4) are not in these messages
    }
  }

 private:
  const char* p_;
  const char* end_;
};

StatusOr<WireValue> DecodeValueWire(const std::string& bytes) {
  WireValue v;
  WireReader r(bytes);
  while (!r.done()) {
    std::uint64_t key;
    if (!r.Varint(&key)) return DataLossError("Summary.Value: truncated key");
    const int field = static_cast<int>(key >> 3), type = static_cast<int>(key & 7);
    if (field == 1 && type == 2) {
      if (!r.LengthDelimited(&v.tag)) return DataLossError("Summary.Value: truncated tag");
    } else if (field == 2 && type == 5) {
      std::string raw;
      if (!r.Bytes(4, &raw)) return DataLossError("Summary.Value " + v.tag + ": truncated simple_value");
      std::uint32_t bits = 0;
      for (int i = 0; i < 4; ++i) bits |= std::uint32_t{static_cast<unsigned char>(raw[i])} << (8 * i);
      std::memcpy(&v.simple_value, &bits, 4);
      v.has_simple_value = true;
    } else if (!r.Skip(type)) {
      return DataLossError("Summary.Value " + v.tag + ": bad field " + std::to_string(field));
    }
  }
  return v;
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream row(line);
  for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// The rows of a CSV file as header name -> cell.
StatusOr<std::vector<std::map<std::string, std::string>>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return InvalidArgumentError(path + ": empty, no header");
  const std::vector<std::string> header = SplitCsvLine(line);
  std::vector<std::map<std::string, std::string>> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != header.size()) {
      return InvalidArgumentError(path + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) +
                                  " fields, the header has " + std::to_string(header.size()));
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

StatusOr<WireEvent> DecodeEventWire(const std::string& bytes) {
  WireEvent e;
  WireReader r(bytes);
  while (!r.done()) {
    std::uint64_t key;
    if (!r.Varint(&key)) return DataLossError("Event: truncated key");
    const int field = static_cast<int>(key >> 3), type = static_cast<int>(key & 7);
    if (field == 2 && type == 0) {
      std::uint64_t step;
      if (!r.Varint(&step)) return DataLossError("Event: truncated step");
      e.step = static_cast<std::int64_t>(step);
    } else if (field == 3 && type == 2) {
      if (!r.LengthDelimited(nullptr)) return DataLossError("Event: truncated file_version");
      e.has_file_version = true;
    } else if (field == 7 && type == 2) {
      std::string log;
      if (!r.LengthDelimited(&log)) return DataLossError("Event: truncated session_log");
      WireReader l(log);
      while (!l.done()) {
        std::uint64_t lkey, status;
        if (!l.Varint(&lkey)) return DataLossError("SessionLog: truncated key");
        if (lkey == ((1u << 3) | 0u)) {
          if (!l.Varint(&status)) return DataLossError("SessionLog: truncated status");
          e.session_start = status == 1;
        } else if (!l.Skip(static_cast<int>(lkey & 7))) {
          return DataLossError("SessionLog: bad field " + std::to_string(lkey >> 3));
        }
      }
    } else if (field == 5 && type == 2) {
      std::string summary;
      if (!r.LengthDelimited(&summary)) return DataLossError("Event: truncated summary");
      e.has_summary = true;
      WireReader s(summary);
      while (!s.done()) {
        std::uint64_t skey;
        if (!s.Varint(&skey)) return DataLossError("Summary: truncated key");
        if (skey == ((1u << 3) | 2u)) {
          std::string value;
          if (!s.LengthDelimited(&value)) return DataLossError("Summary: truncated value");
          CAMRL_ASSIGN_OR_RETURN(WireValue v, DecodeValueWire(value));
          e.values.push_back(std::move(v));
        } else if (!s.Skip(static_cast<int>(skey & 7))) {
          return DataLossError("Summary: bad field " + std::to_string(skey >> 3));
        }
      }
    } else if (!r.Skip(type)) {
      return DataLossError("Event: bad field " + std::to_string(field));
    }
  }
  return e;
}

StatusOr<std::vector<EventScalar>> ReadEventScalars(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const fs::directory_entry& f : fs::directory_iterator(dir, ec)) {
    if (f.path().filename().string().rfind("events.out.tfevents.", 0) == 0) files.push_back(f.path().string());
  }
  if (files.empty()) return NotFoundError(dir + ": no events.out.tfevents.* file");
  std::sort(files.begin(), files.end());
  std::vector<EventScalar> out;
  bool started = false;
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    StatusOr<std::vector<std::string>> records = ParseRecords(ss.str());
    if (!records.ok()) return DataLossError(file + ": " + records.status().message());
    for (std::size_t i = 0; i < records->size(); ++i) {
      const std::string where = file + ": record " + std::to_string(i);
      const std::string& data = (*records)[i];
      Event parsed;
      if (!parsed.ParseFromString(data)) return DataLossError(where + ": not an Event");
      StatusOr<WireEvent> wire = DecodeEventWire(data);
      if (!wire.ok()) return DataLossError(where + ": " + wire.status().message());
      const bool parsed_start = parsed.has_session_log() && parsed.session_log().status() == SessionLog::START;
      if (parsed.step() != wire->step || parsed.has_summary() != wire->has_summary ||
          parsed_start != wire->session_start ||
          parsed.summary().value_size() != static_cast<int>(wire->values.size())) {
        return DataLossError(where + ": the generated parser and the wire disagree");
      }
      if (wire->session_start) {
        const std::int64_t from = wire->step;
        if (started) {
          out.erase(std::remove_if(out.begin(), out.end(), [from](const EventScalar& v) { return v.step >= from; }),
                    out.end());
        }
        started = true;
      }
      for (std::size_t k = 0; k < wire->values.size(); ++k) {
        const SummaryValue& pv = parsed.summary().value(static_cast<int>(k));
        const WireValue& wv = wire->values[k];
        if (!wv.has_simple_value) {
          return DataLossError(where + ": tag " + wv.tag + " has no simple_value (field 2) on the wire");
        }
        const float parsed_value = pv.simple_value();
        if (pv.tag() != wv.tag || !pv.has_simple_value() ||
            std::memcmp(&wv.simple_value, &parsed_value, sizeof(float)) != 0) {
          return DataLossError(where + ": tag " + wv.tag + ": the generated parser and the wire disagree");
        }
        out.push_back({wire->step, wv.tag, wv.simple_value});
      }
    }
  }
  return out;
}

StatusOr<std::vector<ExpectedScalar>> ExpectedFromMetricsCsv(const std::string& path) {
  // learner/run_dir.cc MetricsCsv::WriteTensorBoard.
  static const std::pair<const char*, const char*> kTags[] = {
      {"loss", "train/loss"},
      {"mean_q", "train/mean_q"},
      {"updates_per_s", "train/updates_per_s"},
      {"env_steps", "train/env_steps"},
      {"eval_score", "eval/score"},
      {"eval_a", "eval/a"},
      {"eval_b", "eval/b"},
      {"eval_mean_final_error", "eval/mean_final_error"},
      {"eval_mean_episode_reward", "eval/mean_episode_reward"},
      // Only in a run with a validation split.
      {"train_eval_score", "train_eval/score"},
      {"train_eval_a", "train_eval/a"},
      {"train_eval_b", "train_eval/b"},
      {"train_eval_mean_final_error", "train_eval/mean_final_error"}};
  CAMRL_ASSIGN_OR_RETURN(auto rows, ReadCsv(path));
  std::vector<ExpectedScalar> out;
  std::optional<std::int64_t> previous;
  bool previous_eval = false;
  for (auto& row : rows) {
    auto u = row.find("update");
    if (u == row.end()) return InvalidArgumentError(path + ": no column 'update'");
    const std::int64_t step = std::strtoll(u->second.c_str(), nullptr, 10);
    const bool eval = !row["eval_score"].empty();
    const bool old_style_eval = previous && step == *previous && eval && !previous_eval;
    if (previous && step <= *previous && !old_style_eval) {
      out.erase(std::remove_if(out.begin(), out.end(), [step](const ExpectedScalar& v) { return *v.step >= step; }),
                out.end());
    }
    previous = step;
    previous_eval = eval;
    for (const auto& [column, tag] : kTags) {
      auto c = row.find(column);
      if (c != row.end() && !c->second.empty()) out.push_back({tag, step, c->second});
    }
  }
  return out;
}

StatusOr<std::vector<ExpectedScalar>> ExpectedFromServicesCsv(const std::string& path) {
  CAMRL_ASSIGN_OR_RETURN(auto rows, ReadCsv(path));
  std::vector<ExpectedScalar> out;
  for (auto& row : rows) {
    // tools/run/run_services_log.cc ServicesLog::ServiceName.
    const std::string& role = row["role"];
    const std::string& id = row["id"];
    const std::string service = role == "actor" || id != "0" ? role + "-" + id : role;
    out.push_back({service + "/" + row["key"], std::nullopt, row["value"]});
  }
  return out;
}

bool SameValue(const std::string& text, float value) {
  char* end = nullptr;
  const double want = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return false;
  if (std::isnan(want)) return std::isnan(value);
  if (std::isinf(want)) return value == want;
  double tolerance;
  const std::size_t e = text.find_first_of("eE");
  const std::string mantissa = text.substr(0, e);
  const std::size_t dot = mantissa.find('.');
  if (dot != std::string::npos || e != std::string::npos) {
    const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
    const int exponent = e == std::string::npos ? 0 : std::atoi(text.c_str() + e + 1);
    tolerance = 0.5 * std::pow(10.0, exponent - decimals);
  } else {
    tolerance = 5e-6 * std::fabs(want);  // 0 for "0": a zero must be a zero
  }
  tolerance += std::fabs(want) * std::ldexp(1.0, -23);
  return std::fabs(static_cast<double>(value) - want) <= tolerance;
}

std::vector<std::string> CompareScalars(const std::vector<ExpectedScalar>& want,
                                        const std::vector<EventScalar>& got) {
  std::map<std::string, std::vector<const ExpectedScalar*>> want_by_tag;
  std::map<std::string, std::vector<const EventScalar*>> got_by_tag;
  for (const ExpectedScalar& w : want) want_by_tag[w.tag].push_back(&w);
  for (const EventScalar& g : got) got_by_tag[g.tag].push_back(&g);
  std::vector<std::string> problems;
  for (const auto& [tag, ws] : want_by_tag) {
    auto it = got_by_tag.find(tag);
    if (it == got_by_tag.end()) {
      problems.push_back(tag + ": " + std::to_string(ws.size()) + " CSV values, none in the events");
      continue;
    }
    const std::vector<const EventScalar*>& gs = it->second;
    if (gs.size() != ws.size()) {
      problems.push_back(tag + ": " + std::to_string(gs.size()) + " values in the events, " +
                         std::to_string(ws.size()) + " in the CSV");
    }
    for (std::size_t i = 0; i < std::min(gs.size(), ws.size()); ++i) {
      const bool step_ok = !ws[i]->step || *ws[i]->step == gs[i]->step;
      if (!step_ok || !SameValue(ws[i]->text, gs[i]->value)) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.9g", gs[i]->value);
        problems.push_back(tag + ": value " + std::to_string(i) + ": CSV " + ws[i]->text +
                           (ws[i]->step ? " at " + std::to_string(*ws[i]->step) : std::string()) +
                           ", events " + buf + " at " + std::to_string(gs[i]->step));
      }
    }
  }
  for (const auto& [tag, gs] : got_by_tag) {
    if (want_by_tag.count(tag) == 0) {
      problems.push_back(tag + ": " + std::to_string(gs.size()) + " values in the events, not in the CSV");
    }
    std::map<std::int64_t, int> per_step;
    for (const EventScalar* g : gs) {
      if (++per_step[g->step] == 2) problems.push_back(tag + ": two values at step " + std::to_string(g->step));
    }
  }
  return problems;
}

}  // namespace camrl::tb
