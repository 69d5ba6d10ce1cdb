// ChunkLedger: where every chunk of every actor went, as the replay saw it. DDS-free.
//
// Actors number their chunks 0, 1, 2, ... (TrajectoryChunk::sequence, per process), so the
// replay can account for each number it passed: stored in the table, rejected by
// validation, discarded at a stop (received but never inserted), or lost (a number that
// never arrived: received by an earlier replay process after its last snapshot, or in
// transit when a replay died). A restarted actor numbers from 0 again; a sequence number
// below the next expected one starts a new "incarnation" of that actor id.
//
// Invariant, per incarnation: numbered == stored + rejected + discarded + lost, where
// numbered = 1 + the highest sequence seen. The other half of the account is the actor's
// own count of chunks handed to DDS (the actor's ledger file, run_accounting.h): what it
// published beyond `numbered` never reached any replay.
//
// Thread safety: none; the replay service guards it with a mutex.
#ifndef CAMRL_REPLAY_CHUNK_LEDGER_H_
#define CAMRL_REPLAY_CHUNK_LEDGER_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::replay {

struct IncarnationLedger {
  std::uint64_t numbered = 0;   // highest sequence seen + 1
  std::uint64_t stored = 0;     // inserted into the table
  std::uint64_t rejected = 0;   // failed validation
  std::uint64_t discarded = 0;  // received while stopping, never inserted
  std::uint64_t lost = 0;       // sequence numbers that never arrived (gaps)
};

enum class ChunkFate { kStored, kRejected, kDiscarded };

class ChunkLedger {
 public:
  // Accounts for chunk `sequence` of `actor_id`. Must be called in arrival order per actor.
  void Account(std::uint32_t actor_id, std::uint64_t sequence, ChunkFate fate);

  // Incarnations of each actor id seen, oldest first.
  const std::map<std::uint32_t, std::vector<IncarnationLedger>>& actors() const { return actors_; }
  // Sums over every actor and incarnation.
  IncarnationLedger Totals() const;

  // Restores of this ledger from a snapshot (carried across restarts).
  std::uint64_t restores() const { return restores_; }
  void CountRestore() { ++restores_; }

  // Text form stored inside the replay snapshot ("camrl-ledger 1" header, one line per
  // incarnation). Parse fails with DataLoss naming the line when it is malformed.
  std::string Serialize() const;
  static StatusOr<ChunkLedger> Parse(const std::string& text);

  // JSON object {"restores": R, "actors": {"<id>": [{"numbered": .., "stored": .., ...}]}}.
  std::string ToJson() const;

 private:
  std::map<std::uint32_t, std::vector<IncarnationLedger>> actors_;
  std::uint64_t restores_ = 0;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_CHUNK_LEDGER_H_
