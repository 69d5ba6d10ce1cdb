// Picture files in memory and on disk: JPEG (libjpeg-turbo) and PNG (libpng), 8-bit only.
//
// camrl reads the Head Pose Image Database's JPEGs, writes the synthetic set's JPEGs and
// writes PNG pictures (renders, plots, contact sheets). Those two codecs are all it needs,
// so it calls them directly instead of going through OpenCV's image-file module, which on
// Debian links GDAL, OpenEXR, JPEG XL and their dependencies (about 185 MB of shared
// libraries that a training container would carry for nothing). The JPEG paths make the
// same library calls as OpenCV 4.6's codec, so decoded pixels and encoded bytes are the
// same as cv::imdecode's and cv::imencode's (image_codec_test checks both).
#ifndef CAMRL_COMMON_IMAGE_IMAGE_CODEC_H_
#define CAMRL_COMMON_IMAGE_IMAGE_CODEC_H_

#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "common/status.h"

namespace camrl::image {

// Decodes a JPEG or PNG held in memory (told apart by their signatures) into 8-bit BGR,
// three channels whatever the file holds (grey is replicated, PNG alpha dropped, 16-bit
// PNG samples scaled to 8). DataLoss, naming `what`, for anything else: another format,
// a truncated or corrupt file (libjpeg's "premature end" and corrupt-data warnings count
// as errors: a partly grey picture must not reach training silently).
StatusOr<cv::Mat> DecodeImage(std::string_view bytes, const std::string& what);

// Reads and decodes a picture file; NotFound when it cannot be opened.
StatusOr<cv::Mat> ReadImage(const std::string& path);

// Encodes 8-bit BGR (CV_8UC3) or grey (CV_8UC1) as baseline JPEG of `quality` (1-100),
// 4:2:0 chroma, as cv::imencode(".jpg") does.
StatusOr<std::string> EncodeJpeg(const cv::Mat& image, int quality);

// Encodes 8-bit BGR (CV_8UC3), BGRA (CV_8UC4) or grey (CV_8UC1) as PNG.
StatusOr<std::string> EncodePng(const cv::Mat& image);

// Writes `image` as PNG or JPEG (quality 95) by the path's extension (.png, .jpg, .jpeg,
// any case); InvalidArgument for another extension, Unavailable when the file cannot be
// written.
Status WriteImage(const std::string& path, const cv::Mat& image);

}  // namespace camrl::image

#endif  // CAMRL_COMMON_IMAGE_IMAGE_CODEC_H_
