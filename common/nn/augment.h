// Random-shift data augmentation of uint8 frames (DrQ, Kostrikov et al. 2020; RAD, Laskin
// et al. 2020): beyond the paper, aimed at its train/test gap (the future work the paper names).
//
// A frame shifted by (dy, dx) is out(y, x) = in(clamp(y + dy), clamp(x + dx)) with
// coordinates clamped to [0, 63]: DrQ's "pad by replicating the edge, then crop 64x64 at a
// random offset", without materialising the padded image. Offsets are uniform integers in
// [-pad, pad] on each axis, drawn per frame from an Rng, so a batch is a pure function of
// (frames, pad, rng state): deterministic for a seed.
//
// What the learner shifts (learner/learner_core.cc): every s and every s' of the sampled
// batch, each with its OWN offset, as DrQ does. The Q-learning target estimates the value
// of the state behind s', which a shift-invariant Q assigns to every shifted view alike;
// independent offsets keep the target's augmentation noise uncorrelated with the online
// estimate's instead of rewarding the network for matching one particular alignment.
#ifndef CAMRL_COMMON_NN_AUGMENT_H_
#define CAMRL_COMMON_NN_AUGMENT_H_

#include <cstdint>

#include "common/nn/tensor.h"

namespace camrl::nn {

// One 64x64x3 frame (common/frame.h layout) shifted by (dy, dx), |dy|, |dx| <= 63.
// `in` and `out` must not overlap.
void ShiftFrame(const std::uint8_t* in, int dy, int dx, std::uint8_t* out);

// n frames, frame i shifted by its own (dy, dx) uniform in [-pad, pad]^2 (dy drawn first).
// pad 0 copies. REQUIRES 0 <= pad <= 16; in and out do not overlap.
void RandomShiftFrames(const std::uint8_t* in, int n, int pad, Rng* rng, std::uint8_t* out);

// The seed of the augmentation stream of update `step` of a learner seeded `seed`: a
// counter-based stream needs no checkpointed state, so a resumed run augments exactly as
// an uninterrupted one.
std::uint64_t AugmentSeed(std::uint64_t seed, std::int64_t step);

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_AUGMENT_H_
