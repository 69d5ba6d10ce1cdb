#include "tools/render/image_files.h"

#include <cctype>
#include <filesystem>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

namespace camrl::render {
namespace {

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

Status WritePng(const std::string& path, const cv::Mat& image) {
  if (Extension(path) != ".png") return InvalidArgumentError(path + ": picture files must end in .png");
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    return UnavailableError(path + ": cannot write the PNG (" + e.what() + ")");
  }
  if (!ok) return UnavailableError(path + ": cannot write the PNG (is the directory writable?)");
  return Status::Ok();
}

StatusOr<std::unique_ptr<VideoFile>> VideoFile::Create(const std::string& path, double fps,
                                                       cv::Size size) {
  const std::string ext = Extension(path);
  int fourcc = 0;
  if (ext == ".avi") {
    fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else if (ext == ".mp4") {
    fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  } else {
    return InvalidArgumentError(path + ": unsupported video extension '" + ext +
                                "': use .avi (Motion-JPEG) or .mp4 (MPEG-4)");
  }
  if (!(fps > 0) || size.width <= 0 || size.height <= 0) {
    return InvalidArgumentError(path + ": video needs fps > 0 and a non-empty frame size");
  }
  std::unique_ptr<VideoFile> file(new VideoFile());
  file->path_ = path;
  file->size_ = size;
  bool opened = false;
  try {
    opened = file->writer_.open(path, cv::CAP_FFMPEG, fourcc, fps, size, /*isColor=*/true);
  } catch (const cv::Exception& e) {
    return UnavailableError(path + ": OpenCV cannot open a video writer (" + e.what() + ")");
  }
  if (!opened) {
    return UnavailableError(path + ": OpenCV cannot open a video writer for it (is the "
                            "directory writable? try the .avi extension)");
  }
  return file;
}

Status VideoFile::Write(const cv::Mat& frame) {
  if (frame.size() != size_ || frame.type() != CV_8UC3) {
    return InvalidArgumentError(path_ + ": video frame of the wrong size or type");
  }
  if (!writer_.isOpened()) return FailedPreconditionError(path_ + ": video already closed");
  writer_.write(frame);
  ++frames_;
  return Status::Ok();
}

int VideoFile::Close() {
  if (writer_.isOpened()) writer_.release();
  return frames_;
}

VideoFile::~VideoFile() { Close(); }

int CountVideoFrames(const std::string& path) {
  cv::VideoCapture capture;
  try {
    if (!capture.open(path, cv::CAP_FFMPEG)) return -1;
    int n = 0;
    cv::Mat frame;
    while (capture.read(frame)) ++n;
    return n;
  } catch (const cv::Exception&) {
    return -1;
  }
}

void QuietOpenCvLogging() { cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT); }

}  // namespace camrl::render
