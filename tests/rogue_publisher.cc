// camrl_test_rogue: a hostile participant for the multi-process tests. Joins an
// experiment and publishes malformed trajectory chunks (wrong frame size, NaN reward,
// out-of-range action) and weights with a foreign architecture signature, then exits.
//
//   camrl_test_rogue DOMAIN EXPERIMENT COUNT
//
// Prints "rogue sent: frame_size=N non_finite=N action_range=N weights=N" on success.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>

#include "common/frame.h"
#include "common/transport/chunk_channel.h"
#include "common/transport/participant.h"
#include "common/transport/weights_channel.h"

namespace {

using camrl::Status;
using camrl::transport::TrajectoryChunk;

// A well-formed 3-step DCS chunk, spoiled by the caller.
TrajectoryChunk GoodChunk(std::uint64_t episode) {
  TrajectoryChunk c;
  c.episode_id = episode;
  c.policy_version = 1;
  c.frames.assign(4 * camrl::kFrameBytes, 128);
  c.actions = {0, 1, 2};
  c.rewards = {0.1f, 0.2f, 0.3f};
  c.errors = {0.5f, 0.4f, 0.3f};
  c.terminals = {0, 0, 0};
  return c;
}

int Fail(const std::string& what, const Status& s) {
  std::fprintf(stderr, "rogue: %s: %s\n", what.c_str(), s.ToString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: camrl_test_rogue DOMAIN EXPERIMENT COUNT\n");
    return 2;
  }
  const auto domain = static_cast<std::uint32_t>(std::atoi(argv[1]));
  const std::string experiment = argv[2];
  const int count = std::atoi(argv[3]);
  auto participant = camrl::transport::Participant::Create(domain, experiment);
  if (!participant.ok()) return Fail("participant", participant.status());

  camrl::transport::ChunkWriterOptions wo;
  wo.actor_id = 900;  // no real actor has this id
  auto writer = camrl::transport::ChunkWriter::Create(*participant, wo);
  if (!writer.ok()) return Fail("chunk writer", writer.status());
  if (!(*writer)->WaitForReader(std::chrono::seconds(10))) {
    return Fail("chunk writer", camrl::UnavailableError("no replay matched within 10 s"));
  }
  auto weights = camrl::transport::WeightsPublisher::Create(*participant);
  if (!weights.ok()) return Fail("weights publisher", weights.status());

  int sent[3] = {0, 0, 0};
  for (int i = 0; i < count; ++i) {
    TrajectoryChunk bad_frames = GoodChunk(3 * i);
    bad_frames.frames.resize(bad_frames.frames.size() - 100);  // not (steps + 1) * kFrameBytes
    TrajectoryChunk bad_reward = GoodChunk(3 * i + 1);
    bad_reward.rewards[1] = std::numeric_limits<float>::quiet_NaN();
    TrajectoryChunk bad_action = GoodChunk(3 * i + 2);
    bad_action.actions[2] = 17;  // DCS has 5 actions
    TrajectoryChunk* chunks[3] = {&bad_frames, &bad_reward, &bad_action};
    for (int k = 0; k < 3; ++k) {
      Status s = (*writer)->Write(chunks[k]);
      if (!s.ok()) return Fail("write", s);
      ++sent[k];
    }
  }
  // Weights from "another network": a foreign signature hash, a payload that is no
  // checkpoint; the checksum is right, so only the architecture check can catch it.
  camrl::transport::Weights w;
  w.version = 1000000;  // newer than anything the learner has
  w.learner_step = 1;
  w.architecture_hash = 0x0badc0ffee0ddf00ULL;
  w.payload.assign(4096, 0xab);
  Status ws = (*weights)->Publish(&w);
  if (!ws.ok()) return Fail("weights", ws);
  Status fs = (*writer)->Flush(std::chrono::seconds(10));
  if (!fs.ok()) return Fail("flush", fs);
  // Keep the weights writer alive long enough for late-joining readers (TRANSIENT_LOCAL
  // lives as long as the writer).
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::printf("rogue sent: frame_size=%d non_finite=%d action_range=%d weights=1\n", sent[0],
              sent[1], sent[2]);
  return 0;
}
