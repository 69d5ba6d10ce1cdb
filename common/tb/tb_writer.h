// TensorBoard event files: events.out.tfevents.<unix time>.<host> in a run directory,
// readable by TensorBoard's scalar dashboard. Each record is framed as TFRecord:
//   uint64 length (little endian) | uint32 masked CRC32C(length bytes) | data |
//   uint32 masked CRC32C(data)
// with mask(crc) = ((crc >> 15) | (crc << 17)) + 0xa282ead8. Data is a serialized Event
// (idl/tb_event.proto); the first record carries file_version "brain.Event:2".
#ifndef CAMRL_COMMON_TB_TB_WRITER_H_
#define CAMRL_COMMON_TB_TB_WRITER_H_

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace camrl::tb {

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), table-driven.
std::uint32_t Crc32c(const void* data, std::size_t n);
std::uint32_t MaskCrc(std::uint32_t crc);
// One TFRecord frame around `data`.
std::string FrameRecord(const std::string& data);
// Splits a TFRecord byte string into its records, verifying both checksums of each.
// DataLoss names the record index and what is wrong (truncated, length CRC, data CRC).
StatusOr<std::vector<std::string>> ParseRecords(const std::string& bytes);

struct Scalar {
  std::string tag;
  double value = 0;
};

class TbWriter {
 public:
  // Creates dir/events.out.tfevents.<time>.<host> and writes the file_version record.
  static StatusOr<TbWriter> Open(const std::string& dir);
  TbWriter(TbWriter&& other) noexcept;
  TbWriter& operator=(TbWriter&& other) noexcept;
  ~TbWriter();

  // Appends one Event with all `scalars` at `step` (wall time = now) and flushes. Every
  // value is written, 0.0 included (a value-less entry is not a scalar to TensorBoard).
  Status Write(std::int64_t step, const std::vector<Scalar>& scalars);
  // Appends a SessionLog START at `step`: TensorBoard then drops what it has read of this
  // directory's tags at `step` and after. For a writer that goes on from `step` after a
  // restart, so that the steps the earlier life wrote after its last checkpoint do not get
  // a second value; write it before the first values of the new life.
  Status WriteSessionStart(std::int64_t step);
  const std::string& path() const { return path_; }

 private:
  TbWriter(std::FILE* file, std::string path) : file_(file), path_(std::move(path)) {}
  Status WriteRecord(const std::string& data);
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace camrl::tb

#endif  // CAMRL_COMMON_TB_TB_WRITER_H_
