// A contact sheet: one subject's 93 poses on one PNG, so a person can look at a data set
// (real or synthetic) and at the face boxes the loader will use.
#ifndef CAMRL_COMMON_DATA_CONTACT_SHEET_H_
#define CAMRL_COMMON_DATA_CONTACT_SHEET_H_

#include <string>

#include "common/status.h"

namespace camrl::data {

struct ContactSheetOptions {
  int series = 1;          // 1 or 2
  int thumb_width = 128;   // each image scaled to this width (keeps 384:288)
  bool draw_boxes = true;  // overlay the annotated face box
};

// Reads ROOT/PersonNN (strictly, through the loader) and writes a grid with one row per
// tilt (-90..+90) and one column per pan (-90..+90) to `out_png`.
Status WriteContactSheet(const std::string& root, int person, const std::string& out_png,
                         const ContactSheetOptions& options = {});

}  // namespace camrl::data

#endif  // CAMRL_COMMON_DATA_CONTACT_SHEET_H_
