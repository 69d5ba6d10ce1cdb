#include "tools/bench/bench_transport.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <vector>

#include "common/transport/chunk_channel.h"
#include "common/transport/dds_config.h"
#include "common/transport/sample_channel.h"
#include "common/messages/validate.h"
#include "common/transport/weights_channel.h"

namespace camrl::transport {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

TrajectoryChunk MakeChunk(int k) {
  TrajectoryChunk c;
  c.frames.resize(std::size_t(k + 1) * kFrameBytes);
  for (std::size_t i = 0; i < c.frames.size(); ++i) c.frames[i] = static_cast<std::uint8_t>(i * 7);
  c.actions.assign(k, 1);
  c.rewards.assign(k, 0.5f);
  c.errors.assign(k, 0.1f);
  c.terminals.assign(k, 0);
  return c;
}

pid_t Spawn(const std::vector<std::string>& args, const std::string& out_path) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, 1);
    dup2(fd, 2);
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  _exit(127);
}

// Runs `args` with stdout on a pipe; returns the pid and the read end.
pid_t SpawnCapture(const std::vector<std::string>& args, int* read_fd) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  *read_fd = fds[0];
  return pid;
}

std::string ReadAll(int fd) {
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fd, buf, sizeof(buf));
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  close(fd);
  return out;
}

std::string SelfExe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "camrl";
}

// A child `camrl bench transport --child ROLE --child-arg ...` process: separate processes
// so traffic goes through the network stack as between real actors, not Cyclone's
// in-process short cut.
struct Child {
  pid_t pid = -1;
  int fd = -1;
};

Child StartChild(const BenchTransportOptions& o, const std::string& role, const std::vector<std::string>& child_args) {
  std::vector<std::string> args = o.child_prefix;
  args.insert(args.end(), {SelfExe(), "bench", "transport", "--child", role});
  for (const auto& a : child_args) {
    args.push_back("--child-arg");
    args.push_back(a);
  }
  Child c;
  c.pid = SpawnCapture(args, &c.fd);
  return c;
}

std::string FinishChild(Child& c) {
  std::string out = ReadAll(c.fd);
  int st = 0;
  waitpid(c.pid, &st, 0);
  return out;
}

// ---- ingest ----

// acked: each writer waits for its chunk's acknowledgement before it writes the next, as
// actors do with replay.flow_counts_staged (there they wait before asking the flow state, so
// the ack overlaps the next chunk's env steps; here nothing overlaps it: the ceiling).
Status BenchIngest(std::uint32_t domain, const std::string& experiment, const BenchTransportOptions& o,
                   bool acked, BenchTransportResult* r) {
  CAMRL_ASSIGN_OR_RETURN(Participant replay, Participant::Create(domain, experiment));
  // The replay-like reader: validate, then copy every frame into a ring, as the table does.
  const ChunkLimits limits{5, 3, o.chunk_length, 1000.f};
  std::vector<std::uint8_t> ring(std::size_t(4096) * kFrameBytes);
  std::size_t ring_pos = 0;
  std::atomic<std::uint64_t> received{0}, bad{0}, gaps{0};
  std::atomic<std::int64_t> first_ns{0}, last_ns{0};
  std::unordered_map<std::uint32_t, std::uint64_t> next_seq;
  ChunkReaderOptions ro;
  ro.max_queued_chunks = 64;
  CAMRL_ASSIGN_OR_RETURN(auto reader, ChunkReader::Create(replay, ro, [&](TrajectoryChunk&& c) {
    if (!ValidateChunk(c, limits).ok()) ++bad;
    auto [it, fresh] = next_seq.try_emplace(c.actor_id, 0);
    if (c.sequence != it->second) gaps += c.sequence > it->second ? c.sequence - it->second : 1;
    it->second = c.sequence + 1;
    for (int f = 0; f <= c.num_steps(); ++f) {
      std::memcpy(ring.data() + ring_pos * kFrameBytes, c.frame(f), kFrameBytes);
      ring_pos = (ring_pos + 1) % 4096;
    }
    const std::int64_t now = NowNs();
    if (received.fetch_add(1) == 0) first_ns = now;
    last_ns = now;
  }));
  std::vector<Child> children;
  for (int w = 0; w < o.writers; ++w) {
    children.push_back(StartChild(o, "writer", {std::to_string(domain), experiment, std::to_string(w),
                                             std::to_string(o.ingest_seconds), std::to_string(o.chunk_length),
                                             acked ? "acked" : "free"}));
  }
  std::uint64_t written = 0;
  for (auto& c : children) {
    std::istringstream out(FinishChild(c));
    std::string word;
    std::uint64_t n = 0, t = 0;
    double p50 = 0, p99 = 0;
    if (!(out >> word >> n >> word >> t >> word >> p50 >> word >> p99)) {
      return InternalError("bench: a writer process failed");
    }
    written += n;
    r->write_timeouts += t;
    r->ack_p50_ms = std::max(r->ack_p50_ms, p50);  // the slowest writer's
    r->ack_p99_ms = std::max(r->ack_p99_ms, p99);
  }
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (received.load() < written && Clock::now() < deadline) std::this_thread::sleep_for(milliseconds(10));
  r->chunks_written = written;
  r->lost = (written - std::min<std::uint64_t>(written, received.load())) + gaps.load() + bad.load();
  const double secs = static_cast<double>(last_ns.load() - first_ns.load()) * 1e-9;
  r->chunks_per_s = static_cast<double>(received.load()) / (secs > 0 ? secs : o.ingest_seconds);
  r->frames_per_s = r->chunks_per_s * (o.chunk_length + 1);
  const std::size_t k = static_cast<std::size_t>(o.chunk_length);
  r->message_bytes = (k + 1) * kFrameBytes + k * (4 + 4 + 4 + 1) + 64;
  return Status::Ok();
}

Status IngestWriterChild(const std::vector<std::string>& a) {
  if (a.size() != 6) return InvalidArgumentError("writer child: expected 6 arguments");
  const bool acked = a[5] == "acked";
  CAMRL_ASSIGN_OR_RETURN(Participant p, Participant::Create(std::stoul(a[0]), a[1]));
  ChunkWriterOptions wo;
  wo.actor_id = static_cast<std::uint32_t>(std::stoul(a[2]));
  wo.max_blocking_time = milliseconds(1000);
  CAMRL_ASSIGN_OR_RETURN(auto writer, ChunkWriter::Create(p, wo));
  if (!writer->WaitForReader(milliseconds(10000))) return UnavailableError("writer child: no reader matched");
  std::this_thread::sleep_for(milliseconds(200));
  TrajectoryChunk c = MakeChunk(std::stoi(a[4]));
  std::uint64_t n = 0;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::stod(a[3])));
  std::vector<double> ack_ms;  // write call to acknowledgement, acked mode
  while (Clock::now() < end) {
    const std::int64_t t0 = NowNs();
    CAMRL_RETURN_IF_ERROR(writer->Write(&c));
    ++n;
    if (acked) {
      CAMRL_RETURN_IF_ERROR(writer->Flush(milliseconds(10000)));
      ack_ms.push_back(static_cast<double>(NowNs() - t0) * 1e-6);
    }
  }
  CAMRL_RETURN_IF_ERROR(writer->Flush(milliseconds(10000)));
  std::printf("written %llu timeouts %llu ack_p50_ms %.4f ack_p99_ms %.4f\n", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(writer->counters().write_timeouts), Percentile(ack_ms, 0.5),
              Percentile(ack_ms, 0.99));
  return Status::Ok();
}

// ---- ddsperf ceiling ----

// Median of ddsperf sub's per-second "rate X kS/s" over the steady part of the run.
void BenchDdsperf(std::uint32_t domain, const BenchTransportOptions& o, BenchTransportResult* r) {
  const std::string dir = "/tmp/camrl-bench-" + std::to_string(getpid());
  const std::string sub_out = dir + "-sub.txt", pub_out = dir + "-pub.txt";
  const int secs = std::max(2, static_cast<int>(o.ingest_seconds + 0.5));
  const std::string d = std::to_string(domain);
  const pid_t sub = Spawn({"ddsperf", "-i", d, "-k", "all", "-1", "-D", std::to_string(secs + 3), "sub", "waitset"},
                          sub_out);
  std::this_thread::sleep_for(milliseconds(800));
  std::vector<std::string> pub_args = o.child_prefix;  // the publisher sits where our writers do
  pub_args.insert(pub_args.end(), {"ddsperf", "-i", d, "-k", "all", "-D", std::to_string(secs + 1), "pub", "size",
                                   std::to_string(r->message_bytes)});
  const pid_t pub = Spawn(pub_args, pub_out);
  int st = 0;
  waitpid(pub, &st, 0);
  const bool pub_ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
  kill(sub, SIGINT);
  waitpid(sub, &st, 0);
  std::ifstream in(sub_out);
  std::string line;
  std::vector<double> rates;
  while (std::getline(in, line)) {
    const auto at = line.find(" rate ");
    if (line.find(" size ") == std::string::npos || at == std::string::npos) continue;
    std::istringstream s(line.substr(at + 6));
    double v = 0;
    std::string unit;
    s >> v >> unit;
    rates.push_back(unit == "kS/s" ? v * 1e3 : unit == "MS/s" ? v * 1e6 : v);
  }
  if (rates.size() >= 3) rates = std::vector<double>(rates.begin() + 1, rates.end() - 1);  // ramp up / down
  if (rates.empty()) {
    r->ddsperf_note = pub_ok ? "ddsperf sub reported no rate (see " + sub_out + ")"
                             : "ddsperf not runnable (install cyclonedds-tools)";
    return;
  }
  r->ddsperf_msgs_per_s = Percentile(rates, 0.5);
  std::remove(sub_out.c_str());
  std::remove(pub_out.c_str());
}

// ---- weights ----

// The publisher stamps learner_step with its steady-clock time (CLOCK_MONOTONIC, shared by
// all processes of the host); each subscriber process reports publish -> available.
Status BenchWeights(std::uint32_t domain, const std::string& experiment, const BenchTransportOptions& o, int subs,
                    BenchTransportResult* r) {
  const std::string exp = experiment + "-w" + std::to_string(subs);
  CAMRL_ASSIGN_OR_RETURN(Participant learner, Participant::Create(domain, exp));
  CAMRL_ASSIGN_OR_RETURN(auto pub, WeightsPublisher::Create(learner));
  std::vector<Child> children;
  for (int i = 0; i < subs; ++i) {
    children.push_back(StartChild(o, "weights-sub", {std::to_string(domain), exp, std::to_string(o.weights_rounds)}));
  }
  const auto match_deadline = Clock::now() + std::chrono::seconds(20);
  while (pub->matched_subscribers() < subs && Clock::now() < match_deadline) std::this_thread::sleep_for(milliseconds(10));
  if (pub->matched_subscribers() < subs) return UnavailableError("bench: weights subscribers never matched");
  std::this_thread::sleep_for(milliseconds(300));
  Weights w;
  w.architecture_hash = 77;
  w.payload.resize(o.weights_bytes);
  for (std::size_t i = 0; i < w.payload.size(); ++i) w.payload[i] = static_cast<std::uint8_t>(i);
  std::vector<double> publish_ms;
  for (int round = 1; round <= o.weights_rounds; ++round) {
    w.version = static_cast<std::uint64_t>(round);
    w.payload[round % w.payload.size()] ^= 1;  // a different payload every time
    w.learner_step = static_cast<std::uint64_t>(NowNs());
    const auto t0 = Clock::now();
    CAMRL_RETURN_IF_ERROR(pub->Publish(&w));
    publish_ms.push_back(Ms(Clock::now() - t0));
    std::this_thread::sleep_for(milliseconds(50));  // rounds do not overlap
  }
  std::vector<double> latencies;
  for (auto& c : children) {
    std::istringstream out(FinishChild(c));
    double v;
    while (out >> v) latencies.push_back(v);
  }
  if (latencies.empty()) return InternalError("bench: no weights latency reported");
  r->weights_p50_ms[subs] = Percentile(latencies, 0.5);
  r->weights_publish_p50_ms[subs] = Percentile(publish_ms, 0.5);
  r->weights_p99_ms[subs] = Percentile(latencies, 0.99);
  return Status::Ok();
}

Status WeightsSubscriberChild(const std::vector<std::string>& a) {
  if (a.size() != 3) return InvalidArgumentError("weights child: expected 3 arguments");
  CAMRL_ASSIGN_OR_RETURN(Participant p, Participant::Create(std::stoul(a[0]), a[1]));
  // Timed when the version becomes available to PollNewer (what an actor sees), on the
  // subscriber's own thread.
  std::mutex mu;
  std::vector<double> latencies;
  WeightsSubscriberOptions so;
  so.expected_architecture_hash = 77;
  so.on_new_version = [&](const Weights& w) {
    const double ms = static_cast<double>(NowNs() - static_cast<std::int64_t>(w.learner_step)) * 1e-6;
    std::lock_guard<std::mutex> lock(mu);
    latencies.push_back(ms);
  };
  CAMRL_ASSIGN_OR_RETURN(auto sub, WeightsSubscriber::Create(p, so));
  const std::uint64_t rounds = std::stoull(a[2]);
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (!sub->PollNewer(rounds - 1) && Clock::now() < end) std::this_thread::sleep_for(milliseconds(20));
  sub.reset();
  for (double ms : latencies) std::printf("%.4f\n", ms);
  return Status::Ok();
}

// ---- sampling ----

Status BenchSampling(std::uint32_t domain, const std::string& experiment, const BenchTransportOptions& o,
                     BenchTransportResult* r) {
  const std::string exp = experiment + "-s";
  Child server = StartChild(o, "sample-server", {std::to_string(domain), exp});
  CAMRL_ASSIGN_OR_RETURN(Participant learner, Participant::Create(domain, exp));
  Status status;
  for (int in_flight : {1, 2}) {
    SampleClientOptions co;
    co.learner_id = static_cast<std::uint32_t>(in_flight);
    co.batch_size = static_cast<std::uint32_t>(o.sample_batch);
    co.in_flight = in_flight;
    auto client = SampleClient::Create(learner, co);
    if (!client.ok()) {
      status = client.status();
      break;
    }
    status = (*client)->WaitForServer(milliseconds(20000));
    if (!status.ok()) break;
    std::this_thread::sleep_for(milliseconds(200));
    SampleBatch b;
    status = (*client)->Next(&b, milliseconds(5000));  // warm-up
    std::vector<double> rtt;
    const auto start = Clock::now();
    for (int i = 0; i < o.sample_rounds && status.ok(); ++i) {
      const auto t0 = Clock::now();
      status = (*client)->Next(&b, milliseconds(5000));
      rtt.push_back(Ms(Clock::now() - t0));
    }
    if (!status.ok()) break;
    const double secs = std::chrono::duration<double>(Clock::now() - start).count();
    if (in_flight == 1) {
      r->sample_rtt_p50_ms = Percentile(rtt, 0.5);
      r->sample_rtt_p99_ms = Percentile(rtt, 0.99);
    } else {
      r->sample_batches_per_s = o.sample_rounds / secs;
    }
  }
  kill(server.pid, SIGTERM);
  FinishChild(server);
  return status;
}

Status SampleServerChild(const std::vector<std::string>& a) {
  if (a.size() != 2) return InvalidArgumentError("sample child: expected 2 arguments");
  CAMRL_ASSIGN_OR_RETURN(Participant p, Participant::Create(std::stoul(a[0]), a[1]));
  std::vector<std::uint8_t> store(std::size_t(1024) * kFrameBytes, 3);
  std::uint64_t pick = 0;
  CAMRL_ASSIGN_OR_RETURN(auto server, SampleServer::Create(p, {}, [&](const SampleRequest& q, SampleBatch* b) {
    b->Resize(q.batch_size, 0);
    for (std::uint32_t i = 0; i < q.batch_size; ++i) {  // what the table does: two frame copies
      pick = pick * 6364136223846793005ull + 1442695040888963407ull;
      const std::size_t s = (pick >> 33) % 1023;
      std::memcpy(b->obs.data() + i * kFrameBytes, store.data() + s * kFrameBytes, kFrameBytes);
      std::memcpy(b->next_obs.data() + i * kFrameBytes, store.data() + (s + 1) * kFrameBytes, kFrameBytes);
    }
    return Status::Ok();
  }));
  std::this_thread::sleep_for(std::chrono::seconds(120));  // until the parent's SIGTERM
  return Status::Ok();
}

}  // namespace

Status RunBenchTransportChild(const std::string& role, const std::vector<std::string>& args) {
  if (role == "writer") return IngestWriterChild(args);
  if (role == "weights-sub") return WeightsSubscriberChild(args);
  if (role == "sample-server") return SampleServerChild(args);
  return InvalidArgumentError("bench transport: unknown child role '" + role + "'");
}

StatusOr<BenchTransportResult> RunBenchTransport(const BenchTransportOptions& o) {
  if (o.writers < 1 || o.chunk_length < 1 || o.ingest_seconds <= 0) {
    return InvalidArgumentError("bench transport: writers, chunk length and seconds must be positive");
  }
  ConfigureDdsEnvironment();  // children (ddsperf) inherit CYCLONEDDS_URI and CAMRL_DDS_RCVBUF
  const std::uint32_t domain =
      o.domain_id >= 0 ? static_cast<std::uint32_t>(o.domain_id) : 150 + static_cast<std::uint32_t>(getpid()) % 70;
  const std::string experiment = "bench-" + std::to_string(getpid());
  BenchTransportResult r;
  if (o.run_ingest) {
    // Alternate our run and ddsperf's so that load from other processes on the host hits
    // both alike; report the median of each.
    std::vector<double> ours, theirs, acked, ack_p50, ack_p99;
    std::uint64_t written = 0, lost = 0, timeouts = 0;
    for (int round = 0; round < std::max(1, o.ingest_rounds); ++round) {
      BenchTransportResult one;
      CAMRL_RETURN_IF_ERROR(BenchIngest(domain, experiment + "-i" + std::to_string(round), o, /*acked=*/false, &one));
      ours.push_back(one.chunks_per_s);
      if (o.run_acked) {
        BenchTransportResult a;
        CAMRL_RETURN_IF_ERROR(BenchIngest(domain, experiment + "-a" + std::to_string(round), o, /*acked=*/true, &a));
        acked.push_back(a.chunks_per_s);
        ack_p50.push_back(a.ack_p50_ms);
        ack_p99.push_back(a.ack_p99_ms);
        lost += a.lost;
      }
      written += one.chunks_written;
      lost += one.lost;
      timeouts += one.write_timeouts;
      r.message_bytes = one.message_bytes;
      if (o.run_ddsperf) {
        BenchDdsperf(domain, o, &one);
        if (one.ddsperf_msgs_per_s > 0) theirs.push_back(one.ddsperf_msgs_per_s);
        r.ddsperf_note = one.ddsperf_note;
      }
    }
    r.chunks_per_s = Percentile(ours, 0.5);
    r.frames_per_s = r.chunks_per_s * (o.chunk_length + 1);
    r.chunks_written = written;
    r.lost = lost;
    r.write_timeouts = timeouts;
    r.ddsperf_msgs_per_s = Percentile(theirs, 0.5);
    r.acked_chunks_per_s = Percentile(acked, 0.5);
    r.ack_p50_ms = Percentile(ack_p50, 0.5);
    r.ack_p99_ms = Percentile(ack_p99, 0.5);
  }
  if (o.run_weights) {
    for (int subs : {1, 4, 8}) CAMRL_RETURN_IF_ERROR(BenchWeights(domain, experiment, o, subs, &r));
  }
  if (o.run_sampling) CAMRL_RETURN_IF_ERROR(BenchSampling(domain, experiment, o, &r));
  return r;
}

}  // namespace camrl::transport
