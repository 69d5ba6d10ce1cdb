#include "common/transport/chunk_channel.h"

#include "common/transport/participant_impl.h"
#include "common/transport/take.h"
#include "common/transport/wire_convert.h"

namespace camrl::transport {
namespace {
constexpr const char* kTopic = "camrl_chunk";
}

// ---- ChunkWriter ----

struct ChunkWriter::Impl {
  std::shared_ptr<Participant::Impl> participant;
  ChunkWriterOptions options;
  Entity writer;
  std::uint64_t next_sequence = 0;
  std::atomic<std::uint64_t> written{0}, timeouts{0}, blocked_ns{0};
};

ChunkWriter::ChunkWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ChunkWriter::~ChunkWriter() = default;

StatusOr<std::unique_ptr<ChunkWriter>> ChunkWriter::Create(const Participant& participant,
                                                           const ChunkWriterOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  impl->options = options;
  Qos qos = ReliableKeepAllQos(options.max_blocking_time, options.max_queued_chunks);
  CAMRL_ASSIGN_OR_RETURN(impl->writer,
                         impl->participant->CreateWriter(&camrl_wire_TrajectoryChunk_desc, kTopic, qos.get()));
  return std::unique_ptr<ChunkWriter>(new ChunkWriter(std::move(impl)));
}

Status ChunkWriter::Write(TrajectoryChunk* chunk, const std::atomic<bool>* cancel) {
  chunk->actor_id = impl_->options.actor_id;
  chunk->sequence = impl_->next_sequence;
  camrl_wire_TrajectoryChunk wire;
  ToWire(*chunk, &wire);
  for (int attempt = 1;; ++attempt) {
    if (cancel && cancel->load()) return CancelledError("chunk write cancelled");
    const auto start = std::chrono::steady_clock::now();
    const dds_return_t rc = dds_write(impl_->writer.get(), &wire);
    if (rc == DDS_RETCODE_OK) break;
    if (rc != DDS_RETCODE_TIMEOUT) return DdsStatus(rc, "write trajectory chunk");
    // Back-pressure: the replay is not taking. Count it and try again.
    impl_->timeouts.fetch_add(1);
    impl_->blocked_ns.fetch_add(static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start).count()));
    if (impl_->options.max_attempts > 0 && attempt >= impl_->options.max_attempts) {
      return DeadlineExceededError("chunk " + std::to_string(chunk->sequence) + ": replay did not accept it in " +
                                   std::to_string(attempt) + " attempts (is `camrl replay` running?)");
    }
  }
  ++impl_->next_sequence;
  impl_->written.fetch_add(1);
  return Status::Ok();
}

bool ChunkWriter::WaitForReader(std::chrono::milliseconds timeout) {
  const dds_entity_t w = impl_->writer.get();
  return WaitUntil([w] { return MatchedReaders(w) > 0; }, timeout);
}

Status ChunkWriter::Flush(std::chrono::milliseconds timeout) {
  return DdsStatus(dds_wait_for_acks(impl_->writer.get(), DDS_MSECS(timeout.count())), "flush trajectory chunks");
}

ChunkWriter::Counters ChunkWriter::counters() const {
  Counters c;
  c.chunks_written = impl_->written.load();
  c.write_timeouts = impl_->timeouts.load();
  c.blocked_ns = impl_->blocked_ns.load();
  return c;
}

// ---- ChunkReader ----

struct ChunkReader::Impl {
  std::shared_ptr<Participant::Impl> participant;
  Handler handler;
  Entity reader;
  ReaderLoop loop;  // declared after reader: stopped (destroyed) before the reader goes
  std::atomic<std::uint64_t> taken{0};
  std::vector<TrajectoryChunk> batch;  // reader thread only

  void OnData() {
    batch.clear();
    // Up to 16 per wake-up: one waitset round trip per chunk cost a third of the ingest
    // rate. The replay's handler only stages (it blocks only when its staging queue is full,
    // the last-resort back-pressure); chunks taken meanwhile wait here, never dropped.
    TakeInto<camrl_wire_TrajectoryChunk>(
        reader.get(), 16, [](const camrl_wire_TrajectoryChunk& w, TrajectoryChunk* c) { FromWire(w, c); }, &batch);
    for (auto& c : batch) {
      taken.fetch_add(1);
      handler(std::move(c));
    }
  }
};

ChunkReader::ChunkReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ChunkReader::~ChunkReader() { impl_->loop.Stop(); }

StatusOr<std::unique_ptr<ChunkReader>> ChunkReader::Create(const Participant& participant,
                                                           const ChunkReaderOptions& options,
                                                           Handler handler) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  impl->handler = std::move(handler);
  Qos qos = ReliableKeepAllQos(std::chrono::milliseconds(1000), options.max_queued_chunks);
  CAMRL_ASSIGN_OR_RETURN(impl->reader,
                         impl->participant->CreateReader(&camrl_wire_TrajectoryChunk_desc, kTopic, qos.get()));
  Impl* raw = impl.get();
  CAMRL_RETURN_IF_ERROR(
      impl->loop.Start(impl->participant->participant.get(), impl->reader.get(), [raw] { raw->OnData(); }));
  return std::unique_ptr<ChunkReader>(new ChunkReader(std::move(impl)));
}

std::uint64_t ChunkReader::chunks_taken() const { return impl_->taken.load(); }
int ChunkReader::matched_writers() const { return MatchedWriters(impl_->reader.get()); }

}  // namespace camrl::transport
