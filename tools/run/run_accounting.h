// Chunk accounting of a run: where every trajectory chunk of every actor
// went, from two independent sets of counters:
//   - each actor's ledger file (<run_dir>/accounting/actor-<i>.ledger, written by `camrl
//     actor --ledger`, kept in a file mapping that survives SIGKILL): chunks it handed to
//     DDS, per incarnation (process start), and whether that process stopped cleanly;
//   - the replay's accounting JSON (<run_dir>/accounting/replay.json, `camrl replay
//     --accounting`): per actor and incarnation, the chunk numbers it accounted for as
//     stored, rejected, discarded at a stop, or lost (numbers that never arrived: taken by
//     a replay process that died after its last snapshot, or in transit then).
// Per incarnation, published - numbered (the replay's count of numbers passed) is what the
// actor handed to DDS that no replay received: lost at the actor's exit when the actor
// died (SIGKILL), unaccounted when it stopped cleanly (it flushed, so the replay had them).
// A negative difference is unaccounted too. unaccounted must be 0.
#ifndef CAMRL_TOOLS_RUN_RUN_ACCOUNTING_H_
#define CAMRL_TOOLS_RUN_RUN_ACCOUNTING_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::cli {

struct ActorLedgerSlot {
  int incarnation = 0;
  std::uint64_t published = 0;
  char state = 'r';  // r running (or died), c clean stop, f failed stop
};

// Parses an actor ledger file; NotFound when missing, DataLoss naming the line when bad.
StatusOr<std::vector<ActorLedgerSlot>> ReadActorLedger(const std::string& path);

struct ActorAccount {
  int actor = 0;
  int actor_incarnations = 0;   // process starts that published something
  int replay_incarnations = 0;  // numbering restarts the replay saw
  std::uint64_t published = 0, stored = 0, rejected = 0, discarded = 0;
  std::uint64_t lost_since_snapshot = 0;  // gaps the replay counted
  std::uint64_t lost_at_actor_exit = 0;   // handed to DDS by an actor that then died
  std::uint64_t unaccounted = 0;          // must be 0
};

struct RunAccount {
  std::vector<ActorAccount> actors;
  ActorAccount total;  // actor = -1
  std::uint64_t replay_restores = 0;
  bool complete = true;  // false when a file was missing (then `problems` says which)
  std::vector<std::string> problems;
};

// Reads <dir>/replay.json and <dir>/actor-<i>.ledger for i < actors.
RunAccount ComputeRunAccount(const std::string& dir, int actors);

// One line: "chunks: published P = stored S + rejected R + discarded D + lost since
// snapshot L + lost at actor exit X; unaccounted U".
std::string FormatRunAccount(const RunAccount& a);
std::string RunAccountJson(const RunAccount& a);

}  // namespace camrl::cli

#endif  // CAMRL_TOOLS_RUN_RUN_ACCOUNTING_H_
