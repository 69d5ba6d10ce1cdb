// ReplayTable snapshots: a small binary file
//   "CAMRLRP2" | u32 capacity, max_chunk_steps, action_dim | u64 next_frame, begin, end,
//   inserted, evicted, sampled | u32 rng text length, rng text | u32 extra length, extra
//   (the caller's state, e.g. the chunk ledger) | live transitions (obs_frame,
//   action, reward, terminal, continuous actions) | frames [first live obs frame, next_frame)
//   | u64 PayloadChecksum of everything before it.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "replay/replay_table.h"

namespace camrl::replay {
namespace {

constexpr char kMagic[8] = {'C', 'A', 'M', 'R', 'L', 'R', 'P', '2'};
constexpr char kMagicV1[8] = {'C', 'A', 'M', 'R', 'L', 'R', 'P', '1'};  // no extra section

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class Reader {
 public:
  Reader(const std::string& data, const std::string& path) : data_(data), path_(path) {}
  template <typename T>
  Status Get(T* v) {
    if (pos_ + sizeof(T) > data_.size()) return Truncated();
    std::memcpy(v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return Status::Ok();
  }
  Status Bytes(void* dst, std::size_t n) {
    if (pos_ + n > data_.size()) return Truncated();
    std::memcpy(dst, data_.data() + pos_, n);
    pos_ += n;
    return Status::Ok();
  }
  std::size_t pos() const { return pos_; }

 private:
  Status Truncated() const { return DataLossError("replay snapshot " + path_ + ": truncated"); }
  const std::string& data_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

}  // namespace

Status ReplayTable::SaveSnapshot(const std::string& path) const { return WriteSnapshotFile(path, EncodeSnapshot("")); }

std::string ReplayTable::EncodeSnapshot(const std::string& extra) const {
  std::string out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    // Exact size up front: growing a 150 MB string by doubling would briefly hold two
    // copies (measured in the soak: replay peak RSS 1.31x its bound before this).
    const std::uint64_t live = end_ - begin_;
    const std::uint64_t first_frame = begin_ < end_ ? transitions_[begin_ % options_.capacity].obs_frame : next_frame_;
    out.reserve(8 + 12 + 48 + 4 + 64 + 4 + extra.size() + 10000 +
                live * (sizeof(std::uint64_t) + 4 + 4 + 1 + 4 * options_.action_dim) +
                (next_frame_ - first_frame) * kFrameBytes + 8);
    out.append(kMagic, 8);
    Put(&out, options_.capacity);
    Put(&out, static_cast<std::uint32_t>(options_.max_chunk_steps));
    Put(&out, options_.action_dim);
    for (std::uint64_t v : {next_frame_, begin_, end_, counters_.inserted, counters_.evicted, counters_.sampled}) {
      Put(&out, v);
    }
    std::ostringstream rng;
    rng << rng_;
    Put(&out, static_cast<std::uint32_t>(rng.str().size()));
    out += rng.str();
    Put(&out, static_cast<std::uint32_t>(extra.size()));
    out += extra;
    const std::uint32_t dim = options_.action_dim;
    for (std::uint64_t id = begin_; id < end_; ++id) {
      const std::uint64_t slot = id % options_.capacity;
      const Transition& t = transitions_[slot];
      Put(&out, t.obs_frame);
      Put(&out, t.action);
      Put(&out, t.reward);
      Put(&out, t.terminal);
      for (std::uint32_t d = 0; d < dim; ++d) Put(&out, continuous_actions_[slot * dim + d]);
    }
    const std::uint64_t first = begin_ < end_ ? transitions_[begin_ % options_.capacity].obs_frame : next_frame_;
    for (std::uint64_t f = first; f < next_frame_; ++f) {
      out.append(reinterpret_cast<const char*>(FrameSlot(f)), kFrameBytes);
    }
  }
  Put(&out, transport::PayloadChecksum(reinterpret_cast<const std::uint8_t*>(out.data()), out.size()));
  return out;
}

Status ReplayTable::WriteSnapshotFile(const std::string& path, const std::string& out) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return NotFoundError("replay snapshot " + tmp + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::write(fd, out.data() + done, out.size() - done);
    if (n <= 0) {
      ::close(fd);
      return DataLossError("replay snapshot " + tmp + ": write failed: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) return DataLossError("replay snapshot " + tmp + ": fsync/close failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return DataLossError("replay snapshot " + path + ": rename failed: " + std::strerror(errno));
  }
  return Status::Ok();
}

Status ReplayTable::RestoreSnapshot(const std::string& path, std::string* extra) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("replay snapshot " + path + ": cannot open");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string data = buf.str();
  const std::string where = "replay snapshot " + path;
  const bool v1 = data.size() >= 8 && std::memcmp(data.data(), kMagicV1, 8) == 0;
  if (data.size() < 8 + 8 || (!v1 && std::memcmp(data.data(), kMagic, 8) != 0)) {
    return DataLossError(where + ": not a camrl replay snapshot");
  }
  std::uint64_t stored_sum;
  std::memcpy(&stored_sum, data.data() + data.size() - 8, 8);
  if (transport::PayloadChecksum(reinterpret_cast<const std::uint8_t*>(data.data()), data.size() - 8) != stored_sum) {
    return DataLossError(where + ": checksum mismatch (corrupt or truncated)");
  }
  const std::string body = data.substr(8, data.size() - 16);
  Reader r(body, path);
  std::uint32_t capacity = 0, k = 0, dim = 0;
  CAMRL_RETURN_IF_ERROR(r.Get(&capacity));
  CAMRL_RETURN_IF_ERROR(r.Get(&k));
  CAMRL_RETURN_IF_ERROR(r.Get(&dim));
  if (capacity != options_.capacity || k != static_cast<std::uint32_t>(options_.max_chunk_steps) ||
      dim != options_.action_dim) {
    return InvalidArgumentError(where + ": written for capacity " + std::to_string(capacity) + ", chunk length " +
                                std::to_string(k) + ", action_dim " + std::to_string(dim) + "; this table has " +
                                std::to_string(options_.capacity) + ", " + std::to_string(options_.max_chunk_steps) +
                                ", " + std::to_string(options_.action_dim));
  }
  std::uint64_t next_frame, begin, end;
  Counters c;
  CAMRL_RETURN_IF_ERROR(r.Get(&next_frame));
  CAMRL_RETURN_IF_ERROR(r.Get(&begin));
  CAMRL_RETURN_IF_ERROR(r.Get(&end));
  CAMRL_RETURN_IF_ERROR(r.Get(&c.inserted));
  CAMRL_RETURN_IF_ERROR(r.Get(&c.evicted));
  CAMRL_RETURN_IF_ERROR(r.Get(&c.sampled));
  std::uint32_t rng_len;
  CAMRL_RETURN_IF_ERROR(r.Get(&rng_len));
  std::string rng_text(rng_len, '\0');
  CAMRL_RETURN_IF_ERROR(r.Bytes(rng_text.data(), rng_len));
  std::string extra_text;
  if (!v1) {
    std::uint32_t extra_len;
    CAMRL_RETURN_IF_ERROR(r.Get(&extra_len));
    extra_text.resize(extra_len);
    CAMRL_RETURN_IF_ERROR(r.Bytes(extra_text.data(), extra_len));
  }
  if (end < begin || end - begin > capacity) return DataLossError(where + ": bad transition range");
  std::vector<Transition> ts(end - begin);
  std::vector<float> cont((end - begin) * dim);
  for (std::uint64_t i = 0; i < end - begin; ++i) {
    CAMRL_RETURN_IF_ERROR(r.Get(&ts[i].obs_frame));
    CAMRL_RETURN_IF_ERROR(r.Get(&ts[i].action));
    CAMRL_RETURN_IF_ERROR(r.Get(&ts[i].reward));
    CAMRL_RETURN_IF_ERROR(r.Get(&ts[i].terminal));
    for (std::uint32_t d = 0; d < dim; ++d) CAMRL_RETURN_IF_ERROR(r.Get(&cont[i * dim + d]));
  }
  const std::uint64_t first = ts.empty() ? next_frame : ts.front().obs_frame;
  if (first > next_frame || next_frame - first > frame_capacity_ ||
      (!ts.empty() && ts.back().obs_frame + 1 >= next_frame)) {
    return DataLossError(where + ": inconsistent frame range");
  }
  if (body.size() - r.pos() != (next_frame - first) * kFrameBytes) return DataLossError(where + ": frame data size");
  std::mt19937_64 rng;
  std::istringstream rs(rng_text);
  rs >> rng;
  if (!rs) return DataLossError(where + ": bad RNG state");

  std::lock_guard<std::mutex> lock(mu_);
  for (std::uint64_t f = first; f < next_frame; ++f) {
    std::memcpy(FrameSlot(f), body.data() + r.pos() + (f - first) * kFrameBytes, kFrameBytes);
  }
  for (std::uint64_t i = 0; i < ts.size(); ++i) {
    const std::uint64_t slot = (begin + i) % options_.capacity;
    transitions_[slot] = ts[i];
    for (std::uint32_t d = 0; d < dim; ++d) continuous_actions_[slot * dim + d] = cont[i * dim + d];
  }
  next_frame_ = next_frame;
  begin_ = begin;
  end_ = end;
  counters_ = c;
  rng_ = rng;
  if (extra != nullptr) *extra = std::move(extra_text);
  return Status::Ok();
}

}  // namespace camrl::replay
