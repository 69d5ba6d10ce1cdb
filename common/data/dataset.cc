// The HPID loader: scans PersonNN folders strictly, decodes the JPEGs on a few threads and
// prepares each pose as the paper's data preparation says.
#include "common/data/dataset.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/image/image_codec.h"

namespace camrl::data {
namespace fs = std::filesystem;
namespace {

struct Job {
  int subject;
  int index;
  std::string stem_path;  // ROOT/PersonNN/personNNSII<tilt><pan>, no extension
  std::string stem;
};

bool IsCcsPose(int tilt, int pan) { return std::abs(tilt) <= 30 && std::abs(pan) <= 45; }

StatusOr<std::string> ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Decodes and prepares one pose.
Status LoadPose(const Job& job, const LoadOptions& options, PoseImage* pose) {
  const std::string txt_path = job.stem_path + ".txt";
  const std::string jpg_path = job.stem_path + ".jpg";
  CAMRL_ASSIGN_OR_RETURN(std::string text, ReadText(txt_path));
  auto box = ParseHpidAnnotation(text, job.stem + ".jpg");
  if (!box.ok()) return box.status().WithContext(txt_path);
  pose->box = *box;
  const float sx = static_cast<float>(kSceneSide) / kHpidWidth;
  const float sy = static_cast<float>(kSceneSide) / kHpidHeight;
  pose->scene_box = {box->cx * sx, box->cy * sy, box->w * sx, box->h * sy};

  bool want_scene = options.scenes == ScenePoses::kAll ||
                    (options.scenes == ScenePoses::kCcs && IsCcsPose(pose->tilt, pose->pan));
  if (!options.faces && !want_scene) return Status::Ok();

  CAMRL_ASSIGN_OR_RETURN(std::string bytes, ReadText(jpg_path));
  if (bytes.size() < 3 || static_cast<unsigned char>(bytes[0]) != 0xFF ||
      static_cast<unsigned char>(bytes[1]) != 0xD8) {
    return DataLossError(jpg_path + ": not a decodable JPEG (no JPEG signature)");
  }
  CAMRL_ASSIGN_OR_RETURN(cv::Mat image, image::DecodeImage(bytes, jpg_path));
  if (image.cols != kHpidWidth || image.rows != kHpidHeight) {
    return DataLossError(jpg_path + ": image is " + std::to_string(image.cols) + "x" +
                         std::to_string(image.rows) + ", expected 384x288");
  }
  if (options.faces) {
    int x0 = std::max(0, box->cx - box->w / 2), y0 = std::max(0, box->cy - box->h / 2);
    int x1 = std::min(kHpidWidth, box->cx - box->w / 2 + box->w);
    int y1 = std::min(kHpidHeight, box->cy - box->h / 2 + box->h);
    if (x1 - x0 < 2 || y1 - y0 < 2) {
      return InvalidArgumentError(txt_path + ": face box lies outside the image");
    }
    pose->face.resize(kFrameBytes);
    cv::Mat face(kFrameSide, kFrameSide, CV_8UC3, pose->face.data());
    cv::resize(image(cv::Rect(x0, y0, x1 - x0, y1 - y0)), face, face.size(), 0, 0,
               cv::INTER_LINEAR);
  }
  if (want_scene) {
    pose->scene.resize(kSceneBytes);
    cv::Mat scene(kSceneSide, kSceneSide, CV_8UC3, pose->scene.data());
    cv::resize(image, scene, scene.size(), 0, 0, cv::INTER_LINEAR);
  }
  return Status::Ok();
}

// Checks one person folder: every entry a valid name of this person, all 186 files there.
Status ScanPerson(const fs::path& dir, int person) {
  bool have[2][kPosesPerSeries][2] = {};
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::string ext = entry.path().extension().string();
    if (ext != ".jpg" && ext != ".txt") {
      return InvalidArgumentError((dir / name).string() + ": not an HPID file (.jpg or .txt)");
    }
    auto parsed = ParseHpidFileName(name);
    if (!parsed.ok()) return parsed.status().WithContext(dir.string());
    if (parsed->person != person) {
      return InvalidArgumentError((dir / name).string() + ": belongs to person " +
                                  std::to_string(parsed->person) + ", not " +
                                  std::to_string(person));
    }
    have[parsed->series - 1][parsed->index][ext == ".txt"] = true;
  }
  if (ec) return NotFoundError(dir.string() + ": cannot list: " + ec.message());
  for (int s = 0; s < 2; ++s) {
    for (int i = 0; i < kPosesPerSeries; ++i) {
      for (int k = 0; k < 2; ++k) {
        if (have[s][i][k]) continue;
        HpidName n;
        n.person = person;
        n.series = s + 1;
        n.index = i;
        HpidPoseOfIndex(i, &n.tilt, &n.pan);
        return NotFoundError((dir / (HpidFileStem(n) + (k ? ".txt" : ".jpg"))).string() +
                             ": missing");
      }
    }
  }
  return Status::Ok();
}

}  // namespace

const PoseImage* Subject::Find(int tilt, int pan) const {
  int i = HpidPoseIndex(tilt, pan);
  if (i < 0 || i >= static_cast<int>(poses.size())) return nullptr;
  return &poses[i];
}

StatusOr<Dataset> LoadHpid(const std::string& root, const std::vector<int>& persons,
                           const LoadOptions& options) {
  if (persons.empty()) return InvalidArgumentError("no persons asked for from " + root);
  if (options.threads < 1) return InvalidArgumentError("LoadOptions.threads must be >= 1");
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    return NotFoundError(root + ": no such data directory: pass --data DIR (HPID layout, PersonNN folders) or "
                         "write one with `camrl dataset synth --out DIR`");
  }
  Dataset dataset;
  dataset.root = root;
  std::vector<Job> jobs;
  for (int person : persons) {
    if (person < 1 || person > kMaxPerson) {
      return InvalidArgumentError("person " + std::to_string(person) + " not in 1..15");
    }
    fs::path dir = fs::path(root) / HpidPersonDir(person);
    if (!fs::is_directory(dir, ec)) continue;
    CAMRL_RETURN_IF_ERROR(ScanPerson(dir, person));
    dataset.persons.push_back(person);
    for (int series = 1; series <= 2; ++series) {
      Subject subject;
      subject.person = person;
      subject.series = series;
      subject.poses.resize(kPosesPerSeries);
      for (int i = 0; i < kPosesPerSeries; ++i) {
        HpidName n{person, series, i, 0, 0};
        HpidPoseOfIndex(i, &n.tilt, &n.pan);
        subject.poses[i].index = i;
        subject.poses[i].tilt = n.tilt;
        subject.poses[i].pan = n.pan;
        std::string stem = HpidFileStem(n);
        jobs.push_back({static_cast<int>(dataset.subjects.size()), i, (dir / stem).string(), stem});
      }
      dataset.subjects.push_back(std::move(subject));
    }
  }
  if (dataset.subjects.empty()) {
    return FailedPreconditionError("empty split: none of persons " + FormatPersonList(persons) +
                                   " has a folder (PersonNN) in " + root +
                                   ": pick persons that are there, or write them with `camrl dataset synth --out DIR`");
  }
  std::sort(dataset.persons.begin(), dataset.persons.end());

  // Decode on `threads` threads; each job writes only its own pose. The first failing job in
  // file order decides the error, so the message does not depend on scheduling.
  std::vector<Status> results(jobs.size());
  auto work = [&](int t, int nthreads) {
    for (size_t j = t; j < jobs.size(); j += nthreads) {
      const Job& job = jobs[j];
      results[j] = LoadPose(job, options, &dataset.subjects[job.subject].poses[job.index]);
    }
  };
  int nthreads = std::min<int>(options.threads, static_cast<int>(jobs.size()));
  std::vector<std::thread> threads;
  for (int t = 1; t < nthreads; ++t) threads.emplace_back(work, t, nthreads);
  work(0, nthreads);
  for (auto& th : threads) th.join();
  for (const Status& s : results) CAMRL_RETURN_IF_ERROR(s);
  return dataset;
}

}  // namespace camrl::data
