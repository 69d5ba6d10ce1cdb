#include "common/env/env_data.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace camrl::env {
namespace {

using data::kSceneSide;

// The authors' background colour: the per-channel mean of the 5x5 patch at rows/cols 5..9,
// painted over the left 5 columns and bottom 2 rows (which often carry scanner borders).
void PrepareCcsImage(const data::PoseImage& pose, FaceCentre centre, CcsImage* out) {
  out->tilt = pose.tilt;
  out->pan = pose.pan;
  out->scene = pose.scene;
  std::uint8_t* s = out->scene.data();
  for (int c = 0; c < 3; ++c) {
    int sum = 0;
    for (int y = 5; y < 10; ++y)
      for (int x = 5; x < 10; ++x) sum += s[(y * kSceneSide + x) * 3 + c];
    out->background[c] = static_cast<std::uint8_t>(std::lround(sum / 25.0));
  }
  auto paint = [&](int y, int x) {
    std::memcpy(s + (y * kSceneSide + x) * 3, out->background.data(), 3);
  };
  for (int y = 0; y < kSceneSide; ++y)
    for (int x = 0; x < 5; ++x) paint(y, x);
  for (int y = kSceneSide - 2; y < kSceneSide; ++y)
    for (int x = 0; x < kSceneSide; ++x) paint(y, x);
  out->face_w = pose.scene_box.w;
  out->face_h = pose.scene_box.h;
  if (centre == FaceCentre::kBox) {
    out->face_cx = pose.scene_box.cx;
    out->face_cy = pose.scene_box.cy;
    return;
  }
  // In double, as the authors' Python computes it, so the truncations agree.
  const data::FaceBox& b = pose.box;
  const int x0 = std::max(b.cx - b.w / 2, 0), x1 = std::min(b.cx + b.w / 2, data::kHpidWidth);
  const int y0 = std::max(b.cy - b.h / 2, 0), y1 = std::min(b.cy + b.h / 2, data::kHpidHeight);
  const double sx = static_cast<double>(kSceneSide) / data::kHpidWidth;
  const double sy = static_cast<double>(kSceneSide) / data::kHpidHeight;
  const int sx0 = static_cast<int>(x0 * sx), sx1 = static_cast<int>(x1 * sx);
  const int sy0 = static_cast<int>(y0 * sy), sy1 = static_cast<int>(y1 * sy);
  out->face_cx = static_cast<float>((sx0 + sx1) / 2);
  out->face_cy = static_cast<float>((sy0 + sy1) / 2);
}

std::string SubjectName(const data::Subject& s) {
  return data::HpidPersonDir(s.person) + " series " + std::to_string(s.series);
}

}  // namespace

data::LoadOptions LoadOptionsFor(const EnvDataOptions& options) {
  data::LoadOptions load;
  load.faces = options.dcs;
  load.scenes = options.ccs ? data::ScenePoses::kCcs : data::ScenePoses::kNone;
  return load;
}

StatusOr<FaceCentre> ParseFaceCentre(const std::string& name) {
  if (name == "box") return FaceCentre::kBox;
  if (name == "code") return FaceCentre::kCode;
  return InvalidArgumentError("face centre '" + name + "' is not one of: box, code");
}

StatusOr<std::shared_ptr<const EnvData>> PrepareEnvData(const data::Dataset& dataset,
                                                        const EnvDataOptions& options) {
  if (dataset.subjects.empty()) {
    return FailedPreconditionError("no subjects to simulate (empty split of " + dataset.root + ")");
  }
  auto out = std::make_shared<EnvData>();
  out->persons = dataset.persons;
  out->has_dcs = options.dcs;
  out->has_ccs = options.ccs;
  for (const data::Subject& subject : dataset.subjects) {
    EnvSubject es;
    es.person = subject.person;
    es.series = subject.series;
    if (options.dcs) {
      es.faces.resize(kDcsNumTilts * kDcsNumPans);
      for (int t = 0; t < kDcsNumTilts; ++t) {
        for (int p = 0; p < kDcsNumPans; ++p) {
          const data::PoseImage* pose = subject.Find(kDcsTilts[t], kDcsPans[p]);
          if (pose == nullptr || pose->face.size() != kFrameBytes) {
            return FailedPreconditionError(SubjectName(subject) + ": no face crop for tilt " +
                                           std::to_string(kDcsTilts[t]) + " pan " +
                                           std::to_string(kDcsPans[p]) + " (DCS needs it)");
          }
          std::memcpy(es.faces[t * kDcsNumPans + p].data(), pose->face.data(), kFrameBytes);
        }
      }
    }
    if (options.ccs) {
      for (int t : kCcsTilts) {
        for (int p : kCcsPans) {
          const data::PoseImage* pose = subject.Find(t, p);
          if (pose == nullptr || pose->scene.size() != data::kSceneBytes) {
            return FailedPreconditionError(SubjectName(subject) + ": no 256x256 scene for tilt " +
                                           std::to_string(t) + " pan " + std::to_string(p) +
                                           " (CCS needs it; load scenes)");
          }
          es.ccs.emplace_back();
          PrepareCcsImage(*pose, options.face_centre, &es.ccs.back());
        }
      }
    }
    out->subjects.push_back(std::move(es));
  }
  return std::shared_ptr<const EnvData>(std::move(out));
}

}  // namespace camrl::env
