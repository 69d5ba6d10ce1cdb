// The images the simulators step through, prepared once from a loaded Dataset and shared
// (read-only) by every environment of a process.
//
// DCS uses the 64x64 face crops of the 7 x 13 grid (tilt -60..+60, pan -90..+90).
// CCS uses the 256x256 scenes of the 5 x 7 grid (tilt -30..+30, pan -45..+45), each with
// its background colour (the per-channel mean of the 5x5 patch at rows/cols 5..9) painted
// over its left 5 columns and bottom 2 rows, as the authors' code does (the paper's CCS).
#ifndef CAMRL_COMMON_ENV_ENV_DATA_H_
#define CAMRL_COMMON_ENV_ENV_DATA_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/data/dataset.h"
#include "common/frame.h"
#include "common/status.h"

namespace camrl::env {

// DCS grid (the paper's DCS).
constexpr int kDcsTilts[7] = {-60, -30, -15, 0, 15, 30, 60};
constexpr int kDcsPans[13] = {-90, -75, -60, -45, -30, -15, 0, 15, 30, 45, 60, 75, 90};
constexpr int kDcsNumTilts = 7;
constexpr int kDcsNumPans = 13;
// CCS poses (the paper's CCS).
constexpr int kCcsTilts[5] = {-30, -15, 0, 15, 30};
constexpr int kCcsPans[7] = {-45, -30, -15, 0, 15, 30, 45};
constexpr int kCcsNumPoses = 5 * 7;

struct CcsImage {
  int tilt = 0, pan = 0;
  std::vector<std::uint8_t> scene;     // 256x256x3 BGR, background-painted as above
  std::array<std::uint8_t, 3> background{};  // B, G, R
  float face_cx = 0, face_cy = 0;      // face-box centre in scene pixels
  float face_w = 0, face_h = 0;        // face-box size in scene pixels (the annotated box)
};

struct EnvSubject {
  int person = 0, series = 0;
  // faces[t * kDcsNumPans + p] is the crop at (kDcsTilts[t], kDcsPans[p]);
  // each kFrameBytes. Empty when prepared without DCS.
  std::vector<std::array<std::uint8_t, kFrameBytes>> faces;  // kDcsNumTilts * kDcsNumPans
  // ccs[i] for i = tilt_index * 7 + pan_index over kCcsTilts x kCcsPans. Empty without CCS.
  std::vector<CcsImage> ccs;

  const std::uint8_t* Face(int tilt_index, int pan_index) const {
    return faces[tilt_index * kDcsNumPans + pan_index].data();
  }
};

struct EnvData {
  std::vector<int> persons;
  std::vector<EnvSubject> subjects;
  bool has_dcs = false;
  bool has_ccs = false;
};

// Where the CCS face centre (fx, fy) lies in the 256x256 scene.
enum class FaceCentre {
  // the paper's CCS: the centre of the annotated box scaled by (256/384, 256/288), which
  // is fractional (the default).
  kBox,
  // The authors' preprocessing (exp0_preprocess_dataset.py): the box's corners c -+ int(s/2),
  // clipped to the 384x288 image, scaled and truncated to whole pixels; the centre the floor
  // of their mean. On persons 01-10 it is 0 to 2.33 px (L1) from kBox, 1.25 on average, up
  // and to the left.
  kCode,
};

struct EnvDataOptions {
  bool dcs = true;  // prepare the DCS faces (needs Dataset faces)
  bool ccs = true;  // prepare the CCS scenes (needs Dataset scenes of the CCS poses)
  FaceCentre face_centre = FaceCentre::kBox;
};

// What the loader must keep for PrepareEnvData(dataset, options): the face crops for DCS,
// the CCS poses' scenes for CCS.
data::LoadOptions LoadOptionsFor(const EnvDataOptions& options);

// "box" -> kBox, "code" -> kCode; InvalidArgument naming the value otherwise.
StatusOr<FaceCentre> ParseFaceCentre(const std::string& name);

// FailedPrecondition when the dataset has no subjects or lacks the images asked for.
StatusOr<std::shared_ptr<const EnvData>> PrepareEnvData(const data::Dataset& dataset,
                                                        const EnvDataOptions& options = {});

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_ENV_DATA_H_
