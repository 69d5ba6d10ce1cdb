// `camrl accounting --dir DIR --actors N [--json]`: the chunk accounting `camrl run` prints
// at its end, for a deployment without `camrl run` (containers, several hosts): the
// replay's `--accounting` file and every actor's `--ledger` file, gathered into one
// directory as replay.json and actor-<i>.ledger.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/cli/commands.h"
#include "tools/run/run_accounting.h"

namespace camrl::cli {
namespace {

struct AccountingFlags {
  std::string dir;
  int actors = 0;
  bool json = false;
};

// Exit 0 only when every file was there and no chunk is unaccounted, so a script can
// check a deployment's run with the exit code alone.
int PrintAccounting(const AccountingFlags& f) {
  if (!std::filesystem::is_directory(f.dir)) {
    std::fprintf(stderr, "camrl accounting: %s is not a directory\n", f.dir.c_str());
    return 2;
  }
  const RunAccount a = ComputeRunAccount(f.dir, f.actors);
  if (f.json) {
    std::printf("%s\n", RunAccountJson(a).c_str());
  } else {
    std::printf("%s\n", FormatRunAccount(a).c_str());
    for (const ActorAccount& x : a.actors) {
      std::printf("  actor %d: %d incarnation(s), published %llu, stored %llu, lost at actor exit %llu, "
                  "unaccounted %llu\n",
                  x.actor, x.actor_incarnations, static_cast<unsigned long long>(x.published),
                  static_cast<unsigned long long>(x.stored), static_cast<unsigned long long>(x.lost_at_actor_exit),
                  static_cast<unsigned long long>(x.unaccounted));
    }
  }
  for (const std::string& p : a.problems) std::fprintf(stderr, "camrl accounting: %s\n", p.c_str());
  return a.complete && a.total.unaccounted == 0 ? 0 : 1;
}

}  // namespace

void AddAccountingCommand(CLI::App& app) {
  auto flags = std::make_shared<AccountingFlags>();
  CLI::App* cmd = app.add_subcommand(
      "accounting",
      "Where every trajectory chunk of a run went (stored, rejected, discarded, lost), from the replay's "
      "--accounting file and the actors' --ledger files; exits 1 when a file is missing or a chunk is "
      "unaccounted for");
  cmd->add_option("--dir", flags->dir, "Directory holding replay.json and actor-<i>.ledger for i < --actors")
      ->required();
  cmd->add_option("--actors", flags->actors, "Number of actors of the run (their ids are 0..N-1)")
      ->required()
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--json", flags->json, "Print the per-actor accounting as JSON");
  cmd->callback([flags] { throw ExitRequest{PrintAccounting(*flags)}; });
}

}  // namespace camrl::cli
