// The Head Pose Image Database (HPID, "Pointing'04") in memory, prepared as the paper's
// authors prepared it (the paper's data preparation), and the loader that reads it from disk.
//
// On disk (hpid/ABOUT.md):  ROOT/PersonNN/personNNSII<tilt><pan>.jpg  (384x288 JPEG)
//                           ROOT/PersonNN/personNNSII<tilt><pan>.txt  (face box)
// In memory: a Dataset is a list of subjects, one per (person, series); a subject holds all
// 93 poses, each with
//   - face:  the annotated box clipped to the image, resized to 64x64 (a camrl frame,
//            common/frame.h: uint8 BGR HWC, kFrameBytes);
//   - scene: the whole image resized to 256x256 (uint8 BGR HWC, kSceneBytes), and
//   - scene_box: the face box scaled by (256/384, 256/288) into scene pixels.
// The real data set (persons 01-10) and the synthetic one (`camrl dataset synth`) share
// this layout and this loader.
//
// Thread safety: a loaded Dataset is immutable and may be shared between threads.
#ifndef CAMRL_COMMON_DATA_DATASET_H_
#define CAMRL_COMMON_DATA_DATASET_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/frame.h"
#include "common/status.h"

namespace camrl::data {

constexpr int kHpidWidth = 384;
constexpr int kHpidHeight = 288;
constexpr int kSceneSide = 256;
constexpr std::size_t kSceneBytes = std::size_t{kSceneSide} * kSceneSide * 3;
constexpr int kMaxPerson = 15;        // persons 01..15
constexpr int kPosesPerSeries = 93;   // 7 x 13 grid + tilt -90 and +90 at pan 0

// The pose grid of the files. Tilt +-90 exist only with pan 0.
constexpr int kHpidTilts[9] = {-90, -60, -30, -15, 0, 15, 30, 60, 90};
constexpr int kHpidPans[13] = {-90, -75, -60, -45, -30, -15, 0, 15, 30, 45, 60, 75, 90};

// The image index II of pose (tilt, pan) as the files number them: 0 is tilt -90, then the
// 7 x 13 grid row by row (tilt -60 pan -90 is 1, tilt 0 pan 0 is 46), 92 is tilt +90.
// Returns -1 when (tilt, pan) is not an HPID pose.
int HpidPoseIndex(int tilt, int pan);
// The inverse. REQUIRES: 0 <= index < kPosesPerSeries.
void HpidPoseOfIndex(int index, int* tilt, int* pan);

// The parts of a file name "personNNSII<tilt><pan>" (extension not included).
struct HpidName {
  int person = 0;  // 1..15
  int series = 0;  // 1 or 2
  int index = 0;   // 0..92, must agree with (tilt, pan)
  int tilt = 0;    // degrees
  int pan = 0;     // degrees
};
// Strict: "person01146+0+0" or "person01146+0+0.jpg"/".txt"; signs are mandatory; the index
// must be the one of the pose. The error message quotes the name.
StatusOr<HpidName> ParseHpidFileName(const std::string& name);
// "person01146+0+0" for {1, 1, 46, 0, 0}.
std::string HpidFileStem(const HpidName& name);
// "Person01".
std::string HpidPersonDir(int person);

// The HPID annotation: face-box centre and size in pixels of the 384x288 image.
struct FaceBox {
  int cx = 0, cy = 0, w = 0, h = 0;
};
// Parses the .txt text: line 1 the image file name (must equal `image_name`), line 2 blank,
// line 3 "Face", then four integers cx, cy, w, h (w, h > 0, centre inside the image).
// Trailing whitespace and a trailing newline are accepted; anything else is an error.
StatusOr<FaceBox> ParseHpidAnnotation(const std::string& text, const std::string& image_name);
// The inverse (what `camrl dataset synth` writes).
std::string FormatHpidAnnotation(const FaceBox& box, const std::string& image_name);

// A face box in scene (256x256) pixels: the annotation scaled by (256/384, 256/288).
struct SceneBox {
  float cx = 0, cy = 0, w = 0, h = 0;
};

struct PoseImage {
  int index = 0;  // II
  int tilt = 0;   // degrees
  int pan = 0;    // degrees
  FaceBox box;    // as annotated, 384x288 pixels
  SceneBox scene_box;
  std::vector<std::uint8_t> face;   // kFrameBytes (empty when LoadOptions::faces is false)
  std::vector<std::uint8_t> scene;  // kSceneBytes (empty when the scene was not loaded)
};

struct Subject {
  int person = 0;
  int series = 0;
  std::vector<PoseImage> poses;  // kPosesPerSeries entries, poses[i].index == i

  // nullptr when (tilt, pan) is not an HPID pose.
  const PoseImage* Find(int tilt, int pan) const;
};

struct Dataset {
  std::string root;               // the directory it was loaded from
  std::vector<int> persons;       // the persons found, ascending
  std::vector<Subject> subjects;  // sorted by (person, series)

  int num_images() const { return static_cast<int>(subjects.size()) * kPosesPerSeries; }
};

// Which poses keep their 256x256 scene (the scenes are 192 KiB each: DCS needs none, CCS
// only its 35 poses with |tilt| <= 30 and |pan| <= 45).
enum class ScenePoses { kAll, kCcs, kNone };

struct LoadOptions {
  bool faces = true;                    // keep the 64x64 face crops
  ScenePoses scenes = ScenePoses::kAll; // which scenes to keep
  int threads = 2;                      // JPEG decoding threads (>= 1)
};

// Loads the given persons (1..15) from `root`. A person whose PersonNN folder is absent is
// skipped (the real set deliberately lacks 11-15); a present person must have both series
// and all 93 poses, each with a valid JPEG of 384x288 and a valid annotation, else the
// error names the file. If none of the persons is present the result is a
// FailedPrecondition error naming the persons and the root ("empty split").
StatusOr<Dataset> LoadHpid(const std::string& root, const std::vector<int>& persons,
                           const LoadOptions& options = {});

// The paper's split by person id: train 01-10, test 11-15.
std::vector<int> DefaultTrainPersons();
std::vector<int> DefaultTestPersons();
// "1-10", "01,03,11-15", "4": person ids in 1..15, ascending and without repeats.
StatusOr<std::vector<int>> ParsePersonList(const std::string& text);
// "01-10" / "01,03,11-15": the compact form of a list (for messages and tables).
std::string FormatPersonList(const std::vector<int>& persons);

}  // namespace camrl::data

#endif  // CAMRL_COMMON_DATA_DATASET_H_
