// Test helpers of tools/render: a fresh temporary directory, running bin/camrl of this
// build (every call bounded by coreutils `timeout`, so a hung command ends the test instead
// of hanging it), and a synthetic person's frontal CCS scene.
#ifndef CAMRL_TOOLS_RENDER_TEST_SUPPORT_H_
#define CAMRL_TOOLS_RENDER_TEST_SUPPORT_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "common/data/dataset.h"
#include "common/data/synth.h"

namespace camrl::render::testing {

inline std::string MakeTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("camrl_render_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(CAMRL_RENDER_TEST_SOURCE_DIR) + "/" + relative;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs `bin/camrl ARGS` (at most 240 s) and returns its exit code and output.
inline CommandResult RunCamrl(const std::string& args, const std::string& log_path) {
  const std::string command = "timeout 240 '" + std::string(CAMRL_RENDER_TEST_BIN) + "' " + args +
                              " > '" + log_path + "' 2>&1";
  CommandResult r;
  const int status = std::system(command.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log_path);
  std::stringstream s;
  s << in.rdbuf();
  r.output = s.str();
  return r;
}

// A synthetic person's frontal picture as CCS uses it: the 384x288 render resized to the
// 256x256 scene (INTER_LINEAR, as the loader does) and the face-box centre in scene pixels.
struct Scene {
  cv::Mat image;  // 256x256 BGR
  double face_x = 0, face_y = 0;
};
inline Scene FrontalScene(int person) {
  data::SynthImage img = data::RenderSyntheticPose(/*seed=*/1, person, /*series=*/1, 0, 0);
  cv::Mat full(data::kHpidHeight, data::kHpidWidth, CV_8UC3, img.bgr.data());
  Scene s;
  cv::resize(full, s.image, cv::Size(data::kSceneSide, data::kSceneSide), 0, 0, cv::INTER_LINEAR);
  s.face_x = img.box.cx * static_cast<double>(data::kSceneSide) / data::kHpidWidth;
  s.face_y = img.box.cy * static_cast<double>(data::kSceneSide) / data::kHpidHeight;
  return s;
}

// "a,b,c\n..." rows of a CSV file with a header line, as numbers.
inline std::vector<std::vector<double>> ReadCsvRows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<double>> rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) row.push_back(std::atof(cell.c_str()));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace camrl::render::testing

#endif  // CAMRL_TOOLS_RENDER_TEST_SUPPORT_H_
