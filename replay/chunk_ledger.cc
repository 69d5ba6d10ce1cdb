#include "replay/chunk_ledger.h"

#include <cinttypes>
#include <cstdio>
#include <sstream>

namespace camrl::replay {

void ChunkLedger::Account(std::uint32_t actor_id, std::uint64_t sequence, ChunkFate fate) {
  std::vector<IncarnationLedger>& list = actors_[actor_id];
  if (list.empty() || sequence < list.back().numbered) list.emplace_back();  // numbering restarted
  IncarnationLedger& a = list.back();
  if (sequence > a.numbered) a.lost += sequence - a.numbered;
  a.numbered = sequence + 1;
  switch (fate) {
    case ChunkFate::kStored: ++a.stored; break;
    case ChunkFate::kRejected: ++a.rejected; break;
    case ChunkFate::kDiscarded: ++a.discarded; break;
  }
}

IncarnationLedger ChunkLedger::Totals() const {
  IncarnationLedger t;
  for (const auto& [id, list] : actors_) {
    for (const IncarnationLedger& a : list) {
      t.numbered += a.numbered;
      t.stored += a.stored;
      t.rejected += a.rejected;
      t.discarded += a.discarded;
      t.lost += a.lost;
    }
  }
  return t;
}

std::string ChunkLedger::Serialize() const {
  std::ostringstream out;
  out << "camrl-ledger 1 restores " << restores_ << "\n";
  for (const auto& [id, list] : actors_) {
    for (const IncarnationLedger& a : list) {
      out << id << ' ' << a.numbered << ' ' << a.stored << ' ' << a.rejected << ' ' << a.discarded << ' '
          << a.lost << "\n";
    }
  }
  return out.str();
}

StatusOr<ChunkLedger> ChunkLedger::Parse(const std::string& text) {
  ChunkLedger l;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) ||
      std::sscanf(line.c_str(), "camrl-ledger 1 restores %" SCNu64, &l.restores_) != 1) {
    return DataLossError("chunk ledger: bad header '" + line + "'");
  }
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::uint32_t id;
    IncarnationLedger a;
    char tail;
    if (std::sscanf(line.c_str(), "%" SCNu32 " %" SCNu64 " %" SCNu64 " %" SCNu64 " %" SCNu64 " %" SCNu64 " %c", &id,
                    &a.numbered, &a.stored, &a.rejected, &a.discarded, &a.lost, &tail) != 6 ||
        a.numbered != a.stored + a.rejected + a.discarded + a.lost) {
      return DataLossError("chunk ledger: line " + std::to_string(n) + " malformed or inconsistent: '" + line + "'");
    }
    l.actors_[id].push_back(a);
  }
  return l;
}

std::string ChunkLedger::ToJson() const {
  std::ostringstream out;
  out << "{\"restores\": " << restores_ << ", \"actors\": {";
  bool first_actor = true;
  for (const auto& [id, list] : actors_) {
    out << (first_actor ? "" : ", ") << '"' << id << "\": [";
    first_actor = false;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const IncarnationLedger& a = list[i];
      out << (i ? ", " : "") << "{\"numbered\": " << a.numbered << ", \"stored\": " << a.stored
          << ", \"rejected\": " << a.rejected << ", \"discarded\": " << a.discarded << ", \"lost\": " << a.lost
          << "}";
    }
    out << "]";
  }
  out << "}}";
  return out.str();
}

}  // namespace camrl::replay
