// `camrl bench transport [--json]`: see bench_transport.h for what is measured.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "common/cli/commands.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/network.h"
#include "common/transport/bench_transport.h"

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
  std::vector<std::string> parts;
  std::string child_role;              // internal: run as a helper process
  std::vector<std::string> child_args;
};

Status Run(const Flags& f) {
  if (!f.child_role.empty()) return transport::RunBenchTransportChild(f.child_role, f.child_args);
  transport::BenchTransportOptions o = f.options;
  o.weights_bytes = f.weights_bytes > 0 ? f.weights_bytes : RealWeightsPayloadBytes();
  o.run_ddsperf = !f.no_ddsperf;
  if (!f.parts.empty()) {
    o.run_ingest = o.run_weights = o.run_sampling = false;
    for (const auto& p : f.parts) {
      if (p == "ingest") o.run_ingest = true;
      else if (p == "weights") o.run_weights = true;
      else if (p == "sampling") o.run_sampling = true;
      else return InvalidArgumentError("--parts: unknown part '" + p + "' (ingest, weights, sampling)");
    }
  }
  CAMRL_ASSIGN_OR_RETURN(transport::BenchTransportResult r, transport::RunBenchTransport(o));
  const double fraction = r.ddsperf_msgs_per_s > 0 ? r.chunks_per_s / r.ddsperf_msgs_per_s : 0;
  std::printf("transport benchmark (Cyclone DDS, loopback, %d writer process(es), chunks of %d steps = %zu bytes)\n",
              o.writers, o.chunk_length, r.message_bytes);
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
    j["chunks_written"] = r.chunks_written;
    j["ingest_rounds"] = o.ingest_rounds;
    j["lost"] = r.lost;
    j["write_timeouts"] = r.write_timeouts;
    j["ddsperf_msgs_per_s"] = r.ddsperf_msgs_per_s;
    j["ingest_fraction_of_ddsperf"] = fraction;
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

}  // namespace

void AddBenchTransportCommand(CLI::App& app) {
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
  cmd->add_option("--child", f->child_role, "Internal: run as the benchmark's helper process")->group("");
  cmd->add_option("--child-arg", f->child_args, "Internal: helper process argument")->group("");
  cmd->callback([f] { ExitOnError("bench transport", Run(*f)); });
}

}  // namespace camrl::cli
