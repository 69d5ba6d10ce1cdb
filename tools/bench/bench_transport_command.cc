// `camrl bench transport [--json]`: see bench_transport.h for what is measured.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/cli/commands.h"
#include "common/cli/progress.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/network.h"
#include "tools/bench/bench_transport.h"
#include "common/transport/participant.h"
#include "common/transport/stats_channel.h"

namespace camrl::cli {
namespace {

// The size of what the learner really broadcasts: the serialised online network of the
// paper's CCS DDQN agent (7 actions, batch norm), so the latency is the deployment's.
std::size_t RealWeightsPayloadBytes() {
  nn::QNetworkOptions q;
  q.outputs = 7;
  nn::QNetwork net(q, /*seed=*/1);
  return checkpoint::SerializeWeights(net, /*version=*/1, /*learner_step=*/0).size();
}

struct Flags {
  transport::BenchTransportOptions options;
  std::size_t weights_bytes = 0;  // 0: RealWeightsPayloadBytes()
  bool json = false;
  bool no_ddsperf = false;
  bool no_acked = false;
  std::vector<std::string> parts;
  std::string child_netns;             // helpers in this network namespace
  std::string child_role;              // internal: run as a helper process
  std::vector<std::string> child_args;
  std::vector<std::string> ingest_flags_given;   // flags that shape the ingest part only
  std::vector<std::string> weights_flags_given;  // the same for the weights part
};

Status Run(const Flags& f) {
  if (!f.child_role.empty()) return transport::RunBenchTransportChild(f.child_role, f.child_args);
  transport::BenchTransportOptions o = f.options;
  o.weights_bytes = f.weights_bytes > 0 ? f.weights_bytes : RealWeightsPayloadBytes();
  o.run_ddsperf = !f.no_ddsperf;
  o.run_acked = !f.no_acked;
  if (!f.child_netns.empty()) o.child_prefix = {"/usr/sbin/ip", "netns", "exec", f.child_netns};
  if (!f.parts.empty()) {
    o.run_ingest = o.run_weights = o.run_sampling = false;
    for (const auto& p : f.parts) {
      if (p == "ingest") o.run_ingest = true;
      else if (p == "weights") o.run_weights = true;
      else if (p == "sampling") o.run_sampling = true;
      else return InvalidArgumentError("--parts: unknown part '" + p + "' (ingest, weights, sampling)");
    }
  }
  if (!o.run_ingest && !f.ingest_flags_given.empty()) {
    return InvalidArgumentError(f.ingest_flags_given.front() + " shapes the ingest part, which --parts leaves out");
  }
  if (!o.run_weights && !f.weights_flags_given.empty()) {
    return InvalidArgumentError(f.weights_flags_given.front() + " shapes the weights part, which --parts leaves out");
  }
  // Progress with an ETA from the benchmark's own schedule: each ingest round runs ours and
  // ddsperf for ingest_seconds plus about 2 s of process start-up and discovery; weights and
  // sampling take a few seconds per part. Drawn from a side thread while the benchmark runs.
  double expected_s = 0;
  if (o.run_ingest) {
    expected_s += o.ingest_rounds * (o.ingest_seconds + 2) * (1 + (o.run_ddsperf ? 1 : 0) + (o.run_acked ? 1 : 0));
  }
  if (o.run_weights) expected_s += 3 * 3.0;
  if (o.run_sampling) expected_s += 4;
  std::atomic<bool> done{false};
  std::thread progress([&] {
    cli::ProgressBar bar("bench transport (seconds, estimated)", expected_s);
    const auto t0 = std::chrono::steady_clock::now();
    while (!done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      bar.Update(std::min(el, expected_s * 0.99));
    }
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bar.set_total(took);
    bar.set_done(took);
    bar.Finish();
  });
  StatusOr<transport::BenchTransportResult> result = transport::RunBenchTransport(o);
  done.store(true);
  progress.join();
  CAMRL_ASSIGN_OR_RETURN(transport::BenchTransportResult r, std::move(result));
  const double fraction = r.ddsperf_msgs_per_s > 0 ? r.chunks_per_s / r.ddsperf_msgs_per_s : 0;
  const std::string where = f.child_netns.empty() ? "loopback" : "helpers in network namespace " + f.child_netns;
  std::printf("transport benchmark (Cyclone DDS, %s, %d writer process(es), chunks of %d steps = %zu bytes)\n",
              where.c_str(), o.writers, o.chunk_length, r.message_bytes);
  if (o.run_ingest) {
    std::printf("  ingest          %10.0f frames/s  %8.0f chunks/s  written %llu  lost %llu  back-pressure %llu\n",
                r.frames_per_s, r.chunks_per_s, static_cast<unsigned long long>(r.chunks_written),
                static_cast<unsigned long long>(r.lost), static_cast<unsigned long long>(r.write_timeouts));
  }
  if (!o.run_ingest) {
  } else if (r.ddsperf_msgs_per_s > 0) {
    std::printf("  ddsperf ceiling %10.0f frames/s  %8.0f msgs/s   -> ingest = %.0f%% of ddsperf\n",
                r.ddsperf_msgs_per_s * (o.chunk_length + 1), r.ddsperf_msgs_per_s, 100 * fraction);
  } else {
    std::printf("  ddsperf ceiling: %s\n", r.ddsperf_note.empty() ? "not run" : r.ddsperf_note.c_str());
  }
  if (o.run_ingest && o.run_acked) {
    std::printf("  acked ingest    %10.0f frames/s  %8.0f chunks/s  (each writer waits for the ack of every chunk, as "
                "with replay.flow_counts_staged): write to ack p50 %.3f ms  p99 %.3f ms\n",
                r.acked_chunks_per_s * (o.chunk_length + 1), r.acked_chunks_per_s, r.ack_p50_ms, r.ack_p99_ms);
  }
  for (const auto& [n, p50] : r.weights_p50_ms) {
    std::printf("  weights %.1f MB to %d subscriber(s): p50 %.2f ms  p99 %.2f ms  (publish call p50 %.2f ms)\n",
                o.weights_bytes / 1e6, n, p50, r.weights_p99_ms.at(n), r.weights_publish_p50_ms.at(n));
  }
  if (o.run_sampling) std::printf("  sample batch %d: round trip p50 %.2f ms  p99 %.2f ms;  %.0f batches/s with 2 in flight\n",
              o.sample_batch, r.sample_rtt_p50_ms, r.sample_rtt_p99_ms, r.sample_batches_per_s);
  if (f.json) {
    nlohmann::json j;
    j["frames_per_s"] = r.frames_per_s;
    j["chunks_per_s"] = r.chunks_per_s;
    j["message_bytes"] = r.message_bytes;
    j["writers"] = o.writers;
    j["child_netns"] = f.child_netns;
    j["chunks_written"] = r.chunks_written;
    j["ingest_rounds"] = o.ingest_rounds;
    j["lost"] = r.lost;
    j["write_timeouts"] = r.write_timeouts;
    j["ddsperf_msgs_per_s"] = r.ddsperf_msgs_per_s;
    j["ingest_fraction_of_ddsperf"] = fraction;
    j["acked_chunks_per_s"] = r.acked_chunks_per_s;
    j["ack_p50_ms"] = r.ack_p50_ms;
    j["ack_p99_ms"] = r.ack_p99_ms;
    nlohmann::json p50, p99;
    for (const auto& [n, v] : r.weights_p50_ms) p50[std::to_string(n)] = v;
    for (const auto& [n, v] : r.weights_p99_ms) p99[std::to_string(n)] = v;
    j["weights_p50_ms"] = p50;
    j["weights_p99_ms"] = p99;
    nlohmann::json pub;
    for (const auto& [n, v] : r.weights_publish_p50_ms) pub[std::to_string(n)] = v;
    j["weights_publish_call_p50_ms"] = pub;
    j["weights_bytes"] = o.weights_bytes;
    j["sample_rtt_p50_ms"] = r.sample_rtt_p50_ms;
    j["sample_rtt_p99_ms"] = r.sample_rtt_p99_ms;
    j["sample_batches_per_s"] = r.sample_batches_per_s;
    std::printf("%s\n", j.dump().c_str());
  }
  std::fflush(stdout);
  return Status::Ok();
}

std::string FormatSeconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

struct ProbeFlags {
  int domain = 0;
  std::string experiment = "camrl";
  std::string role;
  std::uint32_t id = 0;
  double within_s = 10;
};

// The health probe of deploy/docker/docker-compose.yml: healthy when role:id publishes live
// stats on the experiment (a process that hangs, lost its network or finished does not).
Status Probe(const ProbeFlags& f) {
  CAMRL_ASSIGN_OR_RETURN(transport::Participant p,
                         transport::Participant::Create(static_cast<std::uint32_t>(f.domain), f.experiment));
  CAMRL_ASSIGN_OR_RETURN(auto stats, transport::StatsSubscriber::Create(p));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(f.within_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto s = stats->Latest(f.role, f.id)) {
      if (s->Get("final", 0) != 0) {
        return UnavailableError(f.role + " " + std::to_string(f.id) + " has finished (its last stats say final)");
      }
      std::printf("probe: %s %u is alive on domain %d, experiment %s\n", f.role.c_str(), f.id, f.domain,
                  f.experiment.c_str());
      std::fflush(stdout);
      return Status::Ok();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return UnavailableError("no stats from " + f.role + " " + std::to_string(f.id) + " on domain " +
                          std::to_string(f.domain) + ", experiment " + f.experiment + " within " +
                          FormatSeconds(f.within_s) + " s: is it running, and are the DDS peers right?");
}

}  // namespace

static void AddBenchProbeCommand(CLI::App& bench) {
  auto f = std::make_shared<ProbeFlags>();
  CLI::App* cmd = bench.add_subcommand(
      "probe", "Health probe: exit 0 when ROLE ID publishes live stats on the experiment within --within "
               "seconds, else 1 (the containers' health check)");
  cmd->add_option("--domain", f->domain, "DDS domain id (default 0)")->check(CLI::Range(0, 230));
  cmd->add_option("--experiment", f->experiment, "Experiment name / DDS partition (default camrl)");
  cmd->add_option("--role", f->role, "replay, learner or actor")
      ->required()
      ->check(CLI::IsMember({"replay", "learner", "actor"}));
  cmd->add_option("--id", f->id, "The role's id (actors: --id; replay and learner: 0)");
  cmd->add_option("--within", f->within_s, "Seconds to wait for its stats (default 10)")->check(CLI::Range(0.1, 600.0));
  cmd->callback([f] { ExitOnError("bench probe", Probe(*f)); });
}

void AddBenchTransportCommand(CLI::App& app) {
  AddBenchProbeCommand(app);
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "transport",
      "DDS figures: chunk ingest frames/s with zero loss beside ddsperf's ceiling for the same message size, "
      "weight broadcast latency to 1/4/8 subscribers (the real DDQN payload), sample request round trip");
  cmd->add_flag("--json", f->json, "Also print one JSON line (frames_per_s, ddsperf_msgs_per_s, lost, "
                                   "weights_p50_ms, weights_p99_ms, sample_rtt_p50_ms, ...)");
  cmd->add_option("--rounds", f->options.ingest_rounds, "Alternating ingest/ddsperf rounds, medians reported (default 3)")
      ->check(CLI::Range(1, 20));
  cmd->add_option("--seconds", f->options.ingest_seconds, "Duration of one ingest run (default 3)")->check(CLI::Range(0.5, 600.0));
  cmd->add_option("--writers", f->options.writers, "Writer processes (default 1, like ddsperf's one publisher)")->check(CLI::Range(1, 32));
  cmd->add_option("--chunk-length", f->options.chunk_length, "Steps per chunk K (K + 1 frames; default 10)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--domain", f->options.domain_id, "DDS domain id (default 150 + pid % 70)")->check(CLI::Range(0, 230));
  cmd->add_option("--weights-bytes", f->weights_bytes,
                  "Weights payload size in bytes (default: the serialised 7-action DDQN network, ~265 KB)");
  cmd->add_option("--parts", f->parts, "Parts to run: ingest weights sampling (default all)")->delimiter(',');
  cmd->add_flag("--no-ddsperf", f->no_ddsperf, "Skip the ddsperf ceiling");
  cmd->add_flag("--no-acked", f->no_acked,
                "Skip the acknowledged-write ingest rounds (the cost of replay.flow_counts_staged)");
  cmd->add_option("--child-netns", f->child_netns,
                  "Run the helper processes (writers, weight subscribers, sample server, ddsperf pub) in this "
                  "network namespace, i.e. across a link (root; see deploy/bench_netns.sh)");
  cmd->add_option("--child", f->child_role, "Internal: run as the benchmark's helper process")->group("");
  cmd->add_option("--child-arg", f->child_args, "Internal: helper process argument")->group("");
  cmd->callback([f, cmd] {
    for (const char* name : {"--rounds", "--seconds", "--writers", "--chunk-length", "--no-ddsperf", "--no-acked"}) {
      if (cmd->count(name) > 0) f->ingest_flags_given.push_back(name);
    }
    if (cmd->count("--weights-bytes") > 0) f->weights_flags_given.push_back("--weights-bytes");
    ExitOnError("bench transport", Run(*f));
  });
}

}  // namespace camrl::cli
