#include "common/image/image_codec.h"

#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <jpeglib.h>
#include <png.h>

namespace camrl::image {
namespace {

// libjpeg reports errors through a callback that must not return; it jumps back to the
// call that started the work, which then reports the message. Warnings (a truncated file,
// corrupt entropy data) end the work the same way: libjpeg would otherwise fill the rest
// of the picture with grey and carry on.
struct JpegErrors {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void JpegFail(j_common_ptr cinfo) {
  auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, errors->message);
  std::longjmp(errors->jump, 1);
}

void JpegMessage(j_common_ptr cinfo, int level) {
  if (level < 0) JpegFail(cinfo);  // a warning: see above
}

void InitErrors(JpegErrors* errors) {
  jpeg_std_error(&errors->mgr);
  errors->mgr.error_exit = JpegFail;
  errors->mgr.emit_message = JpegMessage;
  errors->message[0] = '\0';
}

// Runs `body` on a libjpeg object that `create` has set up, with libjpeg's errors ending
// the work: false, and `message` filled, on an error. The jump lands in this frame, so the
// callers' lambdas must hold no C++ object with a destructor.
template <typename Cinfo, typename Create, typename Body>
bool RunJpeg(Cinfo* cinfo, Create create, Body body, char* message) {
  JpegErrors errors;
  InitErrors(&errors);
  cinfo->err = &errors.mgr;
  if (setjmp(errors.jump)) {
    std::memcpy(message, errors.message, JMSG_LENGTH_MAX);
    jpeg_destroy(reinterpret_cast<j_common_ptr>(cinfo));
    return false;
  }
  create(cinfo);
  const bool ok = body(cinfo);
  jpeg_destroy(reinterpret_cast<j_common_ptr>(cinfo));
  return ok;
}

// Fills `out` (allocated once the size is known) or `message`.
bool DecodeJpegInto(const unsigned char* data, unsigned long size, cv::Mat* out,
                    char* message) {
  jpeg_decompress_struct cinfo;
  auto create = [](jpeg_decompress_struct* c) { jpeg_create_decompress(c); };
  return RunJpeg(&cinfo, create, [&](jpeg_decompress_struct* c) {
    jpeg_mem_src(c, data, size);
    jpeg_read_header(c, TRUE);
    if (c->num_components == 4) {
      std::snprintf(message, JMSG_LENGTH_MAX, "CMYK JPEG files are not supported");
      return false;
    }
    c->out_color_space = JCS_EXT_BGR;
    c->out_color_components = 3;
    jpeg_start_decompress(c);
    out->create(static_cast<int>(c->output_height), static_cast<int>(c->output_width), CV_8UC3);
    while (c->output_scanline < c->output_height) {
      JSAMPROW row = out->ptr<unsigned char>(static_cast<int>(c->output_scanline));
      jpeg_read_scanlines(c, &row, 1);
    }
    jpeg_finish_decompress(c);
    return true;
  }, message);
}

bool EncodeJpegInto(const cv::Mat& image, int quality, unsigned char** buffer,
                    unsigned long* size, char* message) {
  jpeg_compress_struct cinfo;
  auto create = [](jpeg_compress_struct* c) { jpeg_create_compress(c); };
  return RunJpeg(&cinfo, create, [&](jpeg_compress_struct* c) {
    jpeg_mem_dest(c, buffer, size);
    c->image_width = static_cast<JDIMENSION>(image.cols);
    c->image_height = static_cast<JDIMENSION>(image.rows);
    const bool colour = image.channels() == 3;
    c->input_components = colour ? 3 : 1;
    c->in_color_space = colour ? JCS_EXT_BGR : JCS_GRAYSCALE;
    jpeg_set_defaults(c);
    jpeg_set_quality(c, quality, TRUE);  // TRUE: baseline quantisation tables
    jpeg_start_compress(c, TRUE);
    while (c->next_scanline < c->image_height) {
      // libjpeg's row type is not const; it only reads the input rows.
      JSAMPROW row =
          const_cast<unsigned char*>(image.ptr<unsigned char>(static_cast<int>(c->next_scanline)));
      jpeg_write_scanlines(c, &row, 1);
    }
    jpeg_finish_compress(c);
    return true;
  }, message);
}

bool IsJpeg(std::string_view b) {
  return b.size() >= 3 && static_cast<unsigned char>(b[0]) == 0xFF &&
         static_cast<unsigned char>(b[1]) == 0xD8 && static_cast<unsigned char>(b[2]) == 0xFF;
}

bool IsPng(std::string_view b) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), kSignature, 8) == 0;
}

StatusOr<cv::Mat> DecodePng(std::string_view bytes, const std::string& what) {
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    std::string m = png.message;
    png_image_free(&png);
    return DataLossError(what + ": not a decodable PNG (" + m + ")");
  }
  png.format = PNG_FORMAT_BGR;  // alpha composited on black, 16-bit scaled to 8
  cv::Mat out(static_cast<int>(png.height), static_cast<int>(png.width), CV_8UC3);
  if (!png_image_finish_read(&png, /*background=*/nullptr, out.data,
                             static_cast<png_int_32>(out.step[0]), /*colormap=*/nullptr)) {
    std::string m = png.message;
    png_image_free(&png);
    return DataLossError(what + ": not a decodable PNG (" + m + ")");
  }
  return out;
}

// The path's extension in lower case (".png"), or "".
std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

StatusOr<cv::Mat> DecodeImage(std::string_view bytes, const std::string& what) {
  if (IsPng(bytes)) return DecodePng(bytes, what);
  if (!IsJpeg(bytes)) return DataLossError(what + ": neither a JPEG nor a PNG file");
  cv::Mat out;
  char message[JMSG_LENGTH_MAX] = {0};
  if (!DecodeJpegInto(reinterpret_cast<const unsigned char*>(bytes.data()),
                      static_cast<unsigned long>(bytes.size()), &out, message)) {
    return DataLossError(what + ": not a decodable JPEG (" + message + ")");
  }
  return out;
}

StatusOr<cv::Mat> ReadImage(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open");
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) return DataLossError(path + ": read error");
  return DecodeImage(bytes, path);
}

StatusOr<std::string> EncodeJpeg(const cv::Mat& image, int quality) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1)) {
    return InvalidArgumentError("JPEG encoder: needs a non-empty 8-bit BGR or grey image");
  }
  if (quality < 1 || quality > 100) {
    return InvalidArgumentError("JPEG encoder: quality " + std::to_string(quality) +
                                " is outside 1-100");
  }
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  char message[JMSG_LENGTH_MAX] = {0};
  const bool ok = EncodeJpegInto(image, quality, &buffer, &size, message);
  std::string out;
  if (ok) out.assign(reinterpret_cast<const char*>(buffer), size);
  std::free(buffer);  // jpeg_mem_dest's buffer is malloc'ed, ours to free
  if (!ok) return InternalError(std::string("JPEG encoder: ") + message);
  return out;
}

StatusOr<std::string> EncodePng(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U ||
      (image.channels() != 3 && image.channels() != 4 && image.channels() != 1)) {
    return InvalidArgumentError("PNG encoder: needs a non-empty 8-bit BGR, BGRA or grey image");
  }
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.cols);
  png.height = static_cast<png_uint_32>(image.rows);
  png.format = image.channels() == 3   ? PNG_FORMAT_BGR
               : image.channels() == 4 ? PNG_FORMAT_BGRA
                                       : PNG_FORMAT_GRAY;
  const auto stride = static_cast<png_int_32>(image.step[0]);
  png_alloc_size_t size = 0;
  if (!png_image_write_get_memory_size(png, size, 0, image.data, stride, nullptr)) {
    return InternalError(std::string("PNG encoder: ") + png.message);
  }
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&png, out.data(), &size, 0, image.data, stride, nullptr)) {
    return InternalError(std::string("PNG encoder: ") + png.message);
  }
  out.resize(size);
  return out;
}

Status WriteImage(const std::string& path, const cv::Mat& image) {
  const std::string ext = Extension(path);
  StatusOr<std::string> bytes = InvalidArgumentError("");
  if (ext == ".png") {
    bytes = EncodePng(image);
  } else if (ext == ".jpg" || ext == ".jpeg") {
    bytes = EncodeJpeg(image, 95);
  } else {
    return InvalidArgumentError(path + ": picture files must end in .png or .jpg");
  }
  if (!bytes.ok()) return bytes.status().WithContext(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes->data(), static_cast<std::streamsize>(bytes->size()));
  out.close();
  if (!out) return UnavailableError(path + ": cannot write the picture (is the directory writable?)");
  return Status::Ok();
}

}  // namespace camrl::image
