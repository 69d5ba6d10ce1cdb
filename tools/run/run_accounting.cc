#include "tools/run/run_accounting.h"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace camrl::cli {
namespace {

std::uint64_t Diff(std::uint64_t a, std::uint64_t b) { return a > b ? a - b : 0; }

void Add(ActorAccount* t, const ActorAccount& a) {
  t->actor_incarnations += a.actor_incarnations;
  t->replay_incarnations += a.replay_incarnations;
  t->published += a.published;
  t->stored += a.stored;
  t->rejected += a.rejected;
  t->discarded += a.discarded;
  t->lost_since_snapshot += a.lost_since_snapshot;
  t->lost_at_actor_exit += a.lost_at_actor_exit;
  t->unaccounted += a.unaccounted;
}

}  // namespace

StatusOr<std::vector<ActorLedgerSlot>> ReadActorLedger(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError("actor ledger " + path + ": cannot open");
  std::vector<ActorLedgerSlot> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind("incarnation", 0) != 0) continue;  // header and unused slots
    ActorLedgerSlot s;
    unsigned long long published = 0;
    if (std::sscanf(line.c_str(), "incarnation %d published %llu state %c", &s.incarnation, &published, &s.state) != 3 ||
        (s.state != 'r' && s.state != 'c' && s.state != 'f')) {
      return DataLossError("actor ledger " + path + ": line " + std::to_string(n) + " malformed: '" + line + "'");
    }
    s.published = published;
    out.push_back(s);
  }
  return out;
}

RunAccount ComputeRunAccount(const std::string& dir, int actors) {
  RunAccount r;
  r.total.actor = -1;
  nlohmann::json replay;
  {
    std::ifstream in(dir + "/replay.json");
    std::stringstream text;
    text << in.rdbuf();
    replay = nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
    if (!in || replay.is_discarded() || !replay.contains("ledger")) {
      r.complete = false;
      r.problems.push_back(dir + "/replay.json: missing or malformed");
      replay = nlohmann::json::object();
    }
  }
  const nlohmann::json ledger = replay.value("ledger", nlohmann::json::object());
  r.replay_restores = ledger.value("restores", 0ull);
  const nlohmann::json by_actor = ledger.value("actors", nlohmann::json::object());
  for (int i = 0; i < actors; ++i) {
    ActorAccount a;
    a.actor = i;
    std::vector<ActorLedgerSlot> slots;
    const std::string path = dir + "/actor-" + std::to_string(i) + ".ledger";
    StatusOr<std::vector<ActorLedgerSlot>> read = ReadActorLedger(path);
    if (read.ok()) {
      for (const ActorLedgerSlot& s : *read) {
        if (s.published > 0) slots.push_back(s);
      }
    } else {
      r.complete = false;
      r.problems.push_back(read.status().message());
    }
    std::vector<nlohmann::json> incs;
    if (by_actor.contains(std::to_string(i))) {
      for (const nlohmann::json& j : by_actor[std::to_string(i)]) incs.push_back(j);
    }
    a.actor_incarnations = static_cast<int>(slots.size());
    a.replay_incarnations = static_cast<int>(incs.size());
    std::uint64_t numbered = 0;
    for (const nlohmann::json& j : incs) {
      numbered += j.value("numbered", 0ull);
      a.stored += j.value("stored", 0ull);
      a.rejected += j.value("rejected", 0ull);
      a.discarded += j.value("discarded", 0ull);
      a.lost_since_snapshot += j.value("lost", 0ull);
    }
    bool any_died = false;
    for (const ActorLedgerSlot& s : slots) {
      a.published += s.published;
      any_died = any_died || s.state == 'r';
    }
    if (slots.size() == incs.size()) {
      for (std::size_t k = 0; k < slots.size(); ++k) {
        const std::uint64_t got = incs[k].value("numbered", 0ull);
        a.unaccounted += Diff(got, slots[k].published);  // the replay saw more than was sent
        const std::uint64_t missing = Diff(slots[k].published, got);
        (slots[k].state == 'r' ? a.lost_at_actor_exit : a.unaccounted) += missing;
      }
    } else {  // an incarnation that died before its first chunk arrived: compare totals
      a.unaccounted += Diff(numbered, a.published);
      (any_died ? a.lost_at_actor_exit : a.unaccounted) += Diff(a.published, numbered);
      r.problems.push_back("actor " + std::to_string(i) + ": " + std::to_string(slots.size()) +
                           " publishing starts but the replay saw " + std::to_string(incs.size()) +
                           " numberings (compared in total)");
    }
    Add(&r.total, a);
    r.actors.push_back(a);
  }
  return r;
}

std::string FormatRunAccount(const RunAccount& a) {
  const ActorAccount& t = a.total;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "chunks: published %" PRIu64 " = stored %" PRIu64 " + rejected %" PRIu64 " + discarded at stop %" PRIu64
                " + lost since snapshot %" PRIu64 " + lost at actor exit %" PRIu64 "; unaccounted %" PRIu64
                " (replay restores %" PRIu64 ")%s",
                t.published, t.stored, t.rejected, t.discarded, t.lost_since_snapshot, t.lost_at_actor_exit,
                t.unaccounted, a.replay_restores, a.complete ? "" : " [incomplete]");
  return buf;
}

std::string RunAccountJson(const RunAccount& a) {
  auto one = [](const ActorAccount& x) {
    return nlohmann::json{{"actor", x.actor},
                          {"actor_incarnations", x.actor_incarnations},
                          {"replay_incarnations", x.replay_incarnations},
                          {"published", x.published},
                          {"stored", x.stored},
                          {"rejected", x.rejected},
                          {"discarded_at_stop", x.discarded},
                          {"lost_since_snapshot", x.lost_since_snapshot},
                          {"lost_at_actor_exit", x.lost_at_actor_exit},
                          {"unaccounted", x.unaccounted}};
  };
  nlohmann::json j;
  j["total"] = one(a.total);
  j["actors"] = nlohmann::json::array();
  for (const ActorAccount& x : a.actors) j["actors"].push_back(one(x));
  j["replay_restores"] = a.replay_restores;
  j["complete"] = a.complete;
  j["problems"] = a.problems;
  return j.dump(2) + "\n";
}

}  // namespace camrl::cli
