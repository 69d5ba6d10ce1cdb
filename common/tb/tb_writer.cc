#include "common/tb/tb_writer.h"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "idl/tb_event.pb.h"

namespace camrl::tb {
namespace {

std::array<std::uint32_t, 256> MakeTable() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    t[i] = c;
  }
  return t;
}

void PutLe(std::string* out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint64_t GetLe(const char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

double WallTime() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::uint32_t Crc32c(const void* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = MakeTable();
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t MaskCrc(std::uint32_t crc) { return ((crc >> 15) | (crc << 17)) + 0xa282ead8u; }

std::string FrameRecord(const std::string& data) {
  std::string out;
  out.reserve(data.size() + 16);
  PutLe(&out, data.size(), 8);
  PutLe(&out, MaskCrc(Crc32c(out.data(), 8)), 4);
  out += data;
  PutLe(&out, MaskCrc(Crc32c(data.data(), data.size())), 4);
  return out;
}

StatusOr<std::vector<std::string>> ParseRecords(const std::string& bytes) {
  std::vector<std::string> records;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::string where = "record " + std::to_string(records.size()) + " at byte " + std::to_string(pos);
    if (bytes.size() - pos < 12) return DataLossError(where + ": truncated header");
    const std::uint64_t len = GetLe(bytes.data() + pos, 8);
    if (GetLe(bytes.data() + pos + 8, 4) != MaskCrc(Crc32c(bytes.data() + pos, 8))) {
      return DataLossError(where + ": length checksum mismatch");
    }
    if (bytes.size() - pos - 12 < len + 4) return DataLossError(where + ": truncated data");
    const char* d = bytes.data() + pos + 12;
    if (GetLe(d + len, 4) != MaskCrc(Crc32c(d, len))) return DataLossError(where + ": data checksum mismatch");
    records.emplace_back(d, len);
    pos += 12 + len + 4;
  }
  return records;
}

StatusOr<TbWriter> TbWriter::Open(const std::string& dir) {
  char host[256] = "localhost";
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "localhost");
  host[sizeof host - 1] = '\0';
  const long long t = static_cast<long long>(WallTime());
  const std::string path = dir + "/events.out.tfevents." + std::to_string(t) + "." + host;
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (f == nullptr) return UnavailableError(path + ": cannot open: " + std::strerror(errno));
  TbWriter w(f, path);
  Event e;
  e.set_wall_time(WallTime());
  e.set_step(0);
  e.set_file_version("brain.Event:2");
  CAMRL_RETURN_IF_ERROR(w.WriteRecord(e.SerializeAsString()));
  return w;
}

TbWriter::TbWriter(TbWriter&& o) noexcept : file_(o.file_), path_(std::move(o.path_)) { o.file_ = nullptr; }

TbWriter& TbWriter::operator=(TbWriter&& o) noexcept {
  if (this != &o) {
    if (file_ != nullptr) std::fclose(file_);
    file_ = o.file_;
    path_ = std::move(o.path_);
    o.file_ = nullptr;
  }
  return *this;
}

TbWriter::~TbWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

Status TbWriter::WriteRecord(const std::string& data) {
  const std::string rec = FrameRecord(data);
  if (file_ == nullptr) return FailedPreconditionError(path_ + ": writer is closed");
  if (std::fwrite(rec.data(), 1, rec.size(), file_) != rec.size() || std::fflush(file_) != 0) {
    return UnavailableError(path_ + ": write failed: " + std::strerror(errno));
  }
  return Status::Ok();
}

Status TbWriter::Write(std::int64_t step, const std::vector<Scalar>& scalars) {
  Event e;
  e.set_wall_time(WallTime());
  e.set_step(step);
  Summary* s = e.mutable_summary();
  for (const Scalar& sc : scalars) {
    SummaryValue* v = s->add_value();
    v->set_tag(sc.tag);
    v->set_simple_value(static_cast<float>(sc.value));
  }
  return WriteRecord(e.SerializeAsString());
}

Status TbWriter::WriteSessionStart(std::int64_t step) {
  Event e;
  e.set_wall_time(WallTime());
  e.set_step(step);
  e.mutable_session_log()->set_status(SessionLog::START);
  return WriteRecord(e.SerializeAsString());
}

}  // namespace camrl::tb
