// The fuzz entry points: each runs one input through the production parser or validator
// of one kind of outside input and returns its verdict (OK = accepted). Inputs that are
// accepted go through a round trip or the consumer that follows in production (restore,
// apply, convert), and any disagreement is a CAMRL_CHECK failure, i.e. a crash the fuzzer
// reports. Never crashing and never disagreeing is the property under test.
//
// Used by the libFuzzer executables (fuzz_<name>.cc with CAMRL_LIBFUZZER) and by
// fuzz_regression_test, which replays fuzz/corpus and fuzz/crashes in the normal build.
#ifndef CAMRL_FUZZ_FUZZ_TARGETS_H_
#define CAMRL_FUZZ_FUZZ_TARGETS_H_

#include <cstddef>
#include <cstdint>

#include "common/status.h"

namespace camrl::fuzz {

// The bytes are a config file's text: ParseConfig (parse + Validate), then ToText and a
// re-parse must give the same message.
Status FuzzConfig(const std::uint8_t* data, std::size_t size);

// Byte 0 selects: raw checkpoint file / checkpoint payload in a valid envelope / weights
// payload in a valid envelope / raw weights bytes / rng state text / optimizer state; the
// rest goes through ParseCheckpoint + Restore of DDQN, DDPG and pose learners, LoadWeights
// into the real networks, Rng::Restore or Optimizer::Load.
Status FuzzCheckpoint(const std::uint8_t* data, std::size_t size);

// Byte 0 selects: HPID file name / annotation text (first line of the rest is the
// expected image name) / person list; accepted inputs must survive format + re-parse.
Status FuzzHpid(const std::uint8_t* data, std::size_t size);

// Byte 0 selects one of the seven DDS message types; the rest (FuzzedDataProvider) builds
// its idlc wire struct with arbitrary scalars and sequence lengths that may disagree with
// the declared counts, FromWire converts it as a reader does, and the validator of that
// type judges it. Accepted messages must round-trip through ToWire unchanged.
Status FuzzMessages(const std::uint8_t* data, std::size_t size);

}  // namespace camrl::fuzz

#ifdef CAMRL_LIBFUZZER
#define CAMRL_FUZZ_MAIN(fn)                                                    \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    (void)camrl::fuzz::fn(data, size);                                         \
    return 0;                                                                  \
  }
#else
#define CAMRL_FUZZ_MAIN(fn)
#endif

#endif  // CAMRL_FUZZ_FUZZ_TARGETS_H_
