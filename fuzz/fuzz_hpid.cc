// Fuzz target: the HPID file-name, annotation and person-list parsers (common/data).
#include <string>

#include "common/data/dataset.h"
#include "fuzz/fuzz_targets.h"

namespace camrl::fuzz {
namespace {

enum Mode { kFileName, kAnnotation, kPersonList, kModes };

Status FileName(const std::string& name) {
  StatusOr<data::HpidName> n = data::ParseHpidFileName(name);
  if (!n.ok()) {
    CAMRL_CHECK(!n.status().message().empty());
    return n.status();
  }
  CAMRL_CHECK(n->person >= 1 && n->person <= data::kMaxPerson && (n->series == 1 || n->series == 2));
  CAMRL_CHECK(n->index >= 0 && n->index < data::kPosesPerSeries);
  int tilt = 0, pan = 0;
  data::HpidPoseOfIndex(n->index, &tilt, &pan);
  CAMRL_CHECK(tilt == n->tilt && pan == n->pan);
  // The canonical stem parses back to the same name.
  StatusOr<data::HpidName> again = data::ParseHpidFileName(data::HpidFileStem(*n));
  CAMRL_CHECK(again.ok() && again->person == n->person && again->series == n->series &&
              again->index == n->index && again->tilt == n->tilt && again->pan == n->pan);
  return Status::Ok();
}

// The first line of the input is the image name the annotation must carry.
Status Annotation(const std::string& input) {
  const std::size_t nl = input.find('\n');
  const std::string image = nl == std::string::npos ? input : input.substr(0, nl);
  const std::string text = nl == std::string::npos ? std::string() : input.substr(nl + 1);
  StatusOr<data::FaceBox> box = data::ParseHpidAnnotation(text, image);
  if (!box.ok()) {
    CAMRL_CHECK(!box.status().message().empty());
    return box.status();
  }
  CAMRL_CHECK(box->w > 0 && box->h > 0 && box->cx >= 0 && box->cx < data::kHpidWidth &&
              box->cy >= 0 && box->cy < data::kHpidHeight);
  StatusOr<data::FaceBox> again = data::ParseHpidAnnotation(data::FormatHpidAnnotation(*box, image), image);
  CAMRL_CHECK(again.ok() && again->cx == box->cx && again->cy == box->cy && again->w == box->w &&
              again->h == box->h);
  return Status::Ok();
}

Status PersonList(const std::string& text) {
  StatusOr<std::vector<int>> persons = data::ParsePersonList(text);
  if (!persons.ok()) {
    CAMRL_CHECK(!persons.status().message().empty());
    return persons.status();
  }
  CAMRL_CHECK(!persons->empty());
  for (std::size_t i = 0; i < persons->size(); ++i) {
    CAMRL_CHECK((*persons)[i] >= 1 && (*persons)[i] <= data::kMaxPerson);
    CAMRL_CHECK(i == 0 || (*persons)[i] > (*persons)[i - 1]);
  }
  StatusOr<std::vector<int>> again = data::ParsePersonList(data::FormatPersonList(*persons));
  CAMRL_CHECK(again.ok() && *again == *persons);
  return Status::Ok();
}

}  // namespace

Status FuzzHpid(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return InvalidArgumentError("empty input");
  const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % kModes) {
    case kFileName: return FileName(rest);
    case kAnnotation: return Annotation(rest);
    default: return PersonList(rest);
  }
}

}  // namespace camrl::fuzz

CAMRL_FUZZ_MAIN(FuzzHpid)
