// A synthetic stand-in for the Head Pose Image Database, written in its exact layout so the
// same loader reads it (the built-in data of a fresh machine).
//
// Every person is a distinct identity drawn from the seed: head shape and size, skin tone,
// hair colour and style, eye colour, brow, nose and mouth proportions, ears, background
// colour and texture, lighting direction and strength. The head is a set of ellipsoids
// (skull, hair cap, eyes, brows, nose, lips, ears) rotated by the pose's tilt and pan,
// ray-cast with Lambert shading into a 384x288 image; the annotation is the projected
// bounding box of the face (the skin region, not hair or ears), as HPID annotates it.
// Series 2 of a person shifts lighting and head position slightly.
#ifndef CAMRL_COMMON_DATA_SYNTH_H_
#define CAMRL_COMMON_DATA_SYNTH_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/data/dataset.h"
#include "common/status.h"

namespace camrl::data {

struct SynthOptions {
  int persons = 15;        // persons 01..persons are written (1..15)
  std::uint64_t seed = 1;  // identities are a function of (seed, person)
  int threads = 2;         // rendering threads
  int jpeg_quality = 92;
  // Called on the calling thread, after each image it wrote, with the images written so
  // far by all threads and the total (for a progress line). May be empty.
  std::function<void(int done, int total)> on_progress;
};

// Writes OUT/PersonNN/personNNSII<tilt><pan>.{jpg,txt} for both series and all 93 poses
// of every person. Creates the directories; overwrites existing files.
Status WriteSyntheticHpid(const std::string& out_dir, const SynthOptions& options);

// One rendered image (384x288 BGR, HWC, 3 bytes per pixel) and its face box, for tests.
struct SynthImage {
  std::vector<std::uint8_t> bgr;  // kHpidWidth * kHpidHeight * 3
  FaceBox box;
};
SynthImage RenderSyntheticPose(std::uint64_t seed, int person, int series, int tilt, int pan);

}  // namespace camrl::data

#endif  // CAMRL_COMMON_DATA_SYNTH_H_
