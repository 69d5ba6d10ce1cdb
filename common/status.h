// Status and StatusOr: how failures with outside causes (files, config, network, bad
// messages) travel back to the caller. Programming errors use CAMRL_CHECK and abort.
//
// A Status is cheap to copy when OK (no allocation). The message is written for a user:
// it names what was wrong and where ("person03/person03112-15+0.txt: line 4: expected an
// integer"), so `main` can print it as one line and exit non-zero.
#ifndef CAMRL_COMMON_STATUS_H_
#define CAMRL_COMMON_STATUS_H_

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace camrl {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // bad config, flag or message content
  kNotFound,            // missing file, directory or key
  kDataLoss,            // truncated or corrupt file / checksum mismatch
  kFailedPrecondition,  // state does not allow the call (e.g. empty split)
  kUnavailable,         // peer or service not reachable (yet)
  kDeadlineExceeded,    // timed out
  kResourceExhausted,   // a bound was hit
  kCancelled,           // stop requested
  kInternal,            // an outside library failed in a way we did not expect
};

const char* StatusCodeName(StatusCode code);

class Status {
 public:
  Status() = default;  // OK
  Status(StatusCode code, std::string message);

  static Status Ok() { return Status(); }

  bool ok() const { return rep_ == nullptr; }
  StatusCode code() const { return rep_ ? rep_->code : StatusCode::kOk; }
  const std::string& message() const;
  // "OK" or "<code name>: <message>".
  std::string ToString() const;

  // Returns a copy with `context + ": "` in front of the message (no-op when OK).
  Status WithContext(const std::string& context) const;

 private:
  struct Rep {
    StatusCode code;
    std::string message;
  };
  std::shared_ptr<const Rep> rep_;
};

inline Status InvalidArgumentError(std::string m) { return Status(StatusCode::kInvalidArgument, std::move(m)); }
inline Status NotFoundError(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
inline Status DataLossError(std::string m) { return Status(StatusCode::kDataLoss, std::move(m)); }
inline Status FailedPreconditionError(std::string m) { return Status(StatusCode::kFailedPrecondition, std::move(m)); }
inline Status UnavailableError(std::string m) { return Status(StatusCode::kUnavailable, std::move(m)); }
inline Status DeadlineExceededError(std::string m) { return Status(StatusCode::kDeadlineExceeded, std::move(m)); }
inline Status ResourceExhaustedError(std::string m) { return Status(StatusCode::kResourceExhausted, std::move(m)); }
inline Status CancelledError(std::string m) { return Status(StatusCode::kCancelled, std::move(m)); }
inline Status InternalError(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }

// Either a value or a non-OK Status.
template <typename T>
class StatusOr {
 public:
  StatusOr(const Status& status) : status_(status) {  // NOLINT: implicit by design
    if (status_.ok()) status_ = InternalError("StatusOr constructed from an OK status");
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  // REQUIRES: ok().
  T& value() & { CheckOk(); return *value_; }
  const T& value() const& { CheckOk(); return *value_; }
  T&& value() && { CheckOk(); return std::move(*value_); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  void CheckOk() const {
    if (!status_.ok()) {
      std::fprintf(stderr, "camrl: StatusOr::value() on error: %s\n", status_.ToString().c_str());
      std::abort();
    }
  }
  Status status_;
  std::optional<T> value_;
};

}  // namespace camrl

#define CAMRL_CONCAT_INNER_(a, b) a##b
#define CAMRL_CONCAT_(a, b) CAMRL_CONCAT_INNER_(a, b)

#define CAMRL_RETURN_IF_ERROR(expr)             \
  do {                                          \
    ::camrl::Status camrl_status_ = (expr);     \
    if (!camrl_status_.ok()) return camrl_status_; \
  } while (0)

#define CAMRL_ASSIGN_OR_RETURN(lhs, expr) \
  CAMRL_ASSIGN_OR_RETURN_IMPL_(CAMRL_CONCAT_(camrl_statusor_, __LINE__), lhs, expr)
#define CAMRL_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                 \
  if (!tmp.ok()) return tmp.status();                \
  lhs = std::move(tmp).value()

// Programming-error check: prints file:line and the condition, then aborts.
#define CAMRL_CHECK(cond)                                                          \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                \
    }                                                                              \
  } while (0)

#endif  // CAMRL_COMMON_STATUS_H_
