// Test helper: EnvData built in memory (no files), with images that encode where they came
// from so a test can tell which face or which part of a scene it is looking at.
#ifndef CAMRL_COMMON_ENV_TEST_ENV_DATA_H_
#define CAMRL_COMMON_ENV_TEST_ENV_DATA_H_

#include <memory>

#include "common/env/env_data.h"

namespace camrl::env::testing {

// Face of (subject s, tilt index t, pan index p): every pixel (B, G, R) = (s, t * 16, p * 16).
// CCS scene of subject s, pose i: B = x, G = y, R = 10 * i + s (x, y scene pixels);
// background (7, 7, 7); face centre (100 + i, 120 + s).
inline std::shared_ptr<const EnvData> MakeTestEnvData(int subjects) {
  auto d = std::make_shared<EnvData>();
  d->has_dcs = d->has_ccs = true;
  for (int s = 0; s < subjects; ++s) {
    EnvSubject es;
    es.person = s + 1;
    es.series = 1;
    es.faces.resize(kDcsNumTilts * kDcsNumPans);
    for (int t = 0; t < kDcsNumTilts; ++t)
      for (int p = 0; p < kDcsNumPans; ++p) {
        auto& f = es.faces[t * kDcsNumPans + p];
        for (int i = 0; i < kFramePixels; ++i) {
          f[3 * i] = static_cast<std::uint8_t>(s);
          f[3 * i + 1] = static_cast<std::uint8_t>(t * 16);
          f[3 * i + 2] = static_cast<std::uint8_t>(p * 16);
        }
      }
    for (int i = 0; i < kCcsNumPoses; ++i) {
      CcsImage img;
      img.tilt = kCcsTilts[i / 7];
      img.pan = kCcsPans[i % 7];
      img.background = {7, 7, 7};
      img.face_cx = 100.f + i;
      img.face_cy = 120.f + s;
      img.scene.resize(data::kSceneBytes);
      for (int y = 0; y < data::kSceneSide; ++y)
        for (int x = 0; x < data::kSceneSide; ++x) {
          std::uint8_t* px = &img.scene[(y * data::kSceneSide + x) * 3];
          px[0] = static_cast<std::uint8_t>(x);
          px[1] = static_cast<std::uint8_t>(y);
          px[2] = static_cast<std::uint8_t>(10 * i + s);
        }
      es.ccs.push_back(std::move(img));
    }
    d->subjects.push_back(std::move(es));
  }
  return d;
}

}  // namespace camrl::env::testing

#endif  // CAMRL_COMMON_ENV_TEST_ENV_DATA_H_
