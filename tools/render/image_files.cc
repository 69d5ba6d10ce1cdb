#include "tools/render/image_files.h"

#include <cctype>
#include <filesystem>

#include <opencv2/core/utils/logger.hpp>
#if CAMRL_VIDEO
#include <opencv2/videoio.hpp>
#endif

#include "common/image/image_codec.h"

namespace camrl::render {
namespace {

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

#if !CAMRL_VIDEO
Status NoVideo(const std::string& path) {
  return FailedPreconditionError(path + ": this camrl is built without video files "
                                 "(CAMRL_VIDEO=OFF, as in the container image); use a build "
                                 "with video (deploy/setup.sh) or write pictures instead");
}
#endif

}  // namespace

#if CAMRL_VIDEO
struct VideoFile::Writer {
  cv::VideoWriter writer;
};
struct VideoReader::Capture {
  cv::VideoCapture capture;
  cv::Mat first;  // the frame Open read to check the file, handed out by the first Read
};
bool VideoSupported() { return true; }
#else
struct VideoFile::Writer {};
struct VideoReader::Capture {};
bool VideoSupported() { return false; }
#endif

Status WritePng(const std::string& path, const cv::Mat& image) {
  if (Extension(path) != ".png") return InvalidArgumentError(path + ": picture files must end in .png");
  return image::WriteImage(path, image);
}

StatusOr<std::unique_ptr<VideoFile>> VideoFile::Create(const std::string& path, double fps,
                                                       cv::Size size) {
  const std::string ext = Extension(path);
  if (ext != ".avi" && ext != ".mp4") {
    return InvalidArgumentError(path + ": unsupported video extension '" + ext +
                                "': use .avi (Motion-JPEG) or .mp4 (MPEG-4)");
  }
  if (!(fps > 0) || size.width <= 0 || size.height <= 0) {
    return InvalidArgumentError(path + ": video needs fps > 0 and a non-empty frame size");
  }
#if CAMRL_VIDEO
  const int fourcc = ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                   : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  std::unique_ptr<VideoFile> file(new VideoFile());
  file->path_ = path;
  file->size_ = size;
  file->writer_ = std::make_unique<Writer>();
  bool opened = false;
  try {
    opened = file->writer_->writer.open(path, cv::CAP_FFMPEG, fourcc, fps, size, /*isColor=*/true);
  } catch (const cv::Exception& e) {
    return UnavailableError(path + ": OpenCV cannot open a video writer (" + e.what() + ")");
  }
  if (!opened) {
    return UnavailableError(path + ": OpenCV cannot open a video writer for it (is the "
                            "directory writable? try the .avi extension)");
  }
  return file;
#else
  return NoVideo(path);
#endif
}

Status VideoFile::Write(const cv::Mat& frame) {
  if (frame.size() != size_ || frame.type() != CV_8UC3) {
    return InvalidArgumentError(path_ + ": video frame of the wrong size or type");
  }
#if CAMRL_VIDEO
  if (!writer_ || !writer_->writer.isOpened()) {
    return FailedPreconditionError(path_ + ": video already closed");
  }
  writer_->writer.write(frame);
  ++frames_;
  return Status::Ok();
#else
  return NoVideo(path_);
#endif
}

int VideoFile::Close() {
#if CAMRL_VIDEO
  if (writer_ && writer_->writer.isOpened()) writer_->writer.release();
#endif
  return frames_;
}

VideoFile::~VideoFile() { Close(); }

StatusOr<std::unique_ptr<VideoReader>> VideoReader::Open(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError(path + ": no such video file");
#if CAMRL_VIDEO
  std::unique_ptr<VideoReader> reader(new VideoReader());
  reader->capture_ = std::make_unique<Capture>();
  cv::VideoCapture& capture = reader->capture_->capture;
  try {
    if (!capture.open(path, cv::CAP_FFMPEG) || !capture.read(reader->capture_->first) ||
        reader->capture_->first.empty()) {
      return InvalidArgumentError(path + ": OpenCV cannot read a frame from it (not a video, "
                                  "or a codec this build lacks: try an .avi with Motion-JPEG)");
    }
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(path + ": OpenCV cannot read it (" + std::string(e.what()) + ")");
  }
  const double fps = capture.get(cv::CAP_PROP_FPS);
  if (fps > 0 && fps <= 1000) reader->fps_ = fps;
  return reader;
#else
  return NoVideo(path);
#endif
}

bool VideoReader::Read(cv::Mat* frame) {
#if CAMRL_VIDEO
  if (!capture_) return false;
  if (!capture_->first.empty()) {
    *frame = capture_->first;
    capture_->first = cv::Mat();
    return true;
  }
  try {
    return capture_->capture.read(*frame) && !frame->empty();
  } catch (const cv::Exception&) {
    return false;
  }
#else
  (void)frame;
  return false;
#endif
}

VideoReader::~VideoReader() = default;

int CountVideoFrames(const std::string& path) {
  auto reader = VideoReader::Open(path);
  if (!reader.ok()) return -1;
  int n = 0;
  cv::Mat frame;
  while ((*reader)->Read(&frame)) ++n;
  return n;
}

void QuietOpenCvLogging() { cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT); }

}  // namespace camrl::render
