// Writing pictures, and reading and writing videos with OpenCV, with failures as Status
// values (OpenCV reports some by exception, some by a false return; both end here).
//
// Video containers and codecs (checked on Debian 12's OpenCV 4.6; reading and writing go
// through its FFMPEG backend only):
//   .avi  Motion-JPEG ('MJPG')  - always available, what the commands default to
//   .mp4  MPEG-4 part 2 ('mp4v')
// Anything else is refused with a message naming the two. A build without video
// (CAMRL_VIDEO=OFF: the container image, which leaves out FFmpeg) refuses every video file
// with a message saying so; pictures work in every build.
#ifndef CAMRL_TOOLS_RENDER_IMAGE_FILES_H_
#define CAMRL_TOOLS_RENDER_IMAGE_FILES_H_

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "common/status.h"

namespace camrl::render {

// Writes `image` (8-bit BGR) as PNG; the error names the path.
Status WritePng(const std::string& path, const cv::Mat& image);

// True when this build reads and writes video files.
bool VideoSupported();

// An open video file of fixed frame size; frames must be 8-bit BGR of that size.
class VideoFile {
 public:
  // InvalidArgument for an unsupported extension or a bad size/fps; Unavailable (naming
  // the path) when OpenCV cannot open a writer for it.
  static StatusOr<std::unique_ptr<VideoFile>> Create(const std::string& path, double fps,
                                                     cv::Size size);
  Status Write(const cv::Mat& frame);
  // Flushes and closes; returns the frames written. Called by the destructor if needed.
  int Close();
  ~VideoFile();

  const std::string& path() const { return path_; }
  int frames() const { return frames_; }

 private:
  VideoFile() = default;
  struct Writer;
  std::unique_ptr<Writer> writer_;
  std::string path_;
  cv::Size size_;
  int frames_ = 0;
};

// A video file read frame by frame.
class VideoReader {
 public:
  // NotFound for a missing file; InvalidArgument when no frame can be read from it.
  static StatusOr<std::unique_ptr<VideoReader>> Open(const std::string& path);
  // The next frame (8-bit BGR); false at the end.
  bool Read(cv::Mat* frame);
  // The file's frame rate, or 25 when it names none that is plausible.
  double fps() const { return fps_; }
  ~VideoReader();

 private:
  VideoReader() = default;
  struct Capture;
  std::unique_ptr<Capture> capture_;
  double fps_ = 25;
};

// OpenCV logs its backends' failures to stderr (several lines per unreadable file); the
// commands report failures themselves, in one line, and call this first.
void QuietOpenCvLogging();

// Frames of a video file as OpenCV decodes them (for checks and tests); -1 if unreadable.
int CountVideoFrames(const std::string& path);

}  // namespace camrl::render

#endif  // CAMRL_TOOLS_RENDER_IMAGE_FILES_H_
