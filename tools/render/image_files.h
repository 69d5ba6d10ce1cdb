// Writing pictures and videos with OpenCV, with failures as Status values (OpenCV reports
// some by exception, some by a false return; both end here).
//
// Video containers and codecs (checked on Debian 12's OpenCV 4.6; reading and writing go
// through its FFMPEG backend only):
//   .avi  Motion-JPEG ('MJPG')  - always available, what the commands default to
//   .mp4  MPEG-4 part 2 ('mp4v')
// Anything else is refused with a message naming the two.
#ifndef CAMRL_TOOLS_RENDER_IMAGE_FILES_H_
#define CAMRL_TOOLS_RENDER_IMAGE_FILES_H_

#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "common/status.h"

namespace camrl::render {

// Writes `image` (8-bit BGR) as PNG; the error names the path.
Status WritePng(const std::string& path, const cv::Mat& image);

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
  cv::VideoWriter writer_;
  std::string path_;
  cv::Size size_;
  int frames_ = 0;
};

// OpenCV logs its backends' failures to stderr (several lines per unreadable file); the
// commands report failures themselves, in one line, and call this first.
void QuietOpenCvLogging();

// Frames of a video file as OpenCV decodes them (for checks and tests); -1 if unreadable.
int CountVideoFrames(const std::string& path);

}  // namespace camrl::render

#endif  // CAMRL_TOOLS_RENDER_IMAGE_FILES_H_
