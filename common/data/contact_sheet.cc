#include "common/data/contact_sheet.h"

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/data/dataset.h"
#include "common/image/image_codec.h"

namespace camrl::data {

Status WriteContactSheet(const std::string& root, int person, const std::string& out_png,
                         const ContactSheetOptions& options) {
  if (options.series != 1 && options.series != 2) return InvalidArgumentError("series must be 1 or 2");
  if (options.thumb_width < 32 || options.thumb_width > 384) {
    return InvalidArgumentError("thumb width must be in 32..384");
  }
  LoadOptions lo;
  lo.faces = false;
  lo.scenes = ScenePoses::kNone;
  CAMRL_ASSIGN_OR_RETURN(Dataset ds, LoadHpid(root, {person}, lo));  // validates names, boxes
  const Subject& subject = ds.subjects[options.series - 1];
  const int tw = options.thumb_width, th = tw * kHpidHeight / kHpidWidth;
  const int label_w = 48, label_h = 20;
  cv::Mat sheet(label_h + 9 * th, label_w + 13 * tw, CV_8UC3, cv::Scalar(40, 40, 40));
  auto text = [&](const std::string& s, int x, int y) {
    cv::putText(sheet, s, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(230, 230, 230), 1,
                cv::LINE_AA);
  };
  for (int p = 0; p < 13; ++p) text("pan " + std::to_string(kHpidPans[p]), label_w + p * tw + 4, 14);
  for (int t = 0; t < 9; ++t) text(std::to_string(kHpidTilts[t]), 4, label_h + t * th + th / 2);
  for (const PoseImage& pose : subject.poses) {
    HpidName n{person, options.series, pose.index, pose.tilt, pose.pan};
    std::string path = (std::filesystem::path(root) / HpidPersonDir(person) / (HpidFileStem(n) + ".jpg")).string();
    CAMRL_ASSIGN_OR_RETURN(cv::Mat img, image::ReadImage(path));
    if (options.draw_boxes) {
      const FaceBox& b = pose.box;
      cv::rectangle(img, cv::Rect(b.cx - b.w / 2, b.cy - b.h / 2, b.w, b.h), cv::Scalar(0, 255, 0), 2);
    }
    int t = 0, p = 0;
    while (kHpidTilts[t] != pose.tilt) ++t;
    while (kHpidPans[p] != pose.pan) ++p;
    cv::Mat cell = sheet(cv::Rect(label_w + p * tw, label_h + t * th, tw, th));
    cv::resize(img, cell, cell.size(), 0, 0, cv::INTER_AREA);
  }
  std::error_code ec;
  auto parent = std::filesystem::path(out_png).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  return image::WriteImage(out_png, sheet);
}

}  // namespace camrl::data
