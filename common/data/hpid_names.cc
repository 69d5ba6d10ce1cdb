// File names, annotations and person lists of the HPID layout: strict text parsing.
#include <cctype>
#include <cstdio>
#include <sstream>

#include "common/data/dataset.h"

namespace camrl::data {
namespace {

// Parses a mandatory-sign integer at s[*pos]; advances *pos.
bool ParseSigned(const std::string& s, size_t* pos, int* out) {
  if (*pos >= s.size() || (s[*pos] != '+' && s[*pos] != '-')) return false;
  bool negative = s[*pos] == '-';
  ++*pos;
  size_t start = *pos;
  int value = 0;
  while (*pos < s.size() && std::isdigit(static_cast<unsigned char>(s[*pos])) && *pos - start < 3) {
    value = value * 10 + (s[*pos] - '0');
    ++*pos;
  }
  if (*pos == start) return false;
  *out = negative ? -value : value;
  return true;
}

bool ParseDigits(const std::string& s, size_t pos, size_t count, int* out) {
  if (pos + count > s.size()) return false;
  int value = 0;
  for (size_t i = pos; i < pos + count; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    value = value * 10 + (s[i] - '0');
  }
  *out = value;
  return true;
}

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool ParseInt(const std::string& text, int* out) {
  std::string t = Trim(text);
  if (t.empty() || t.size() > 6) return false;
  size_t i = (t[0] == '-') ? 1 : 0;
  if (i == t.size()) return false;
  int v = 0;
  for (; i < t.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(t[i]))) return false;
    v = v * 10 + (t[i] - '0');
  }
  *out = t[0] == '-' ? -v : v;
  return true;
}

}  // namespace

int HpidPoseIndex(int tilt, int pan) {
  if (pan == 0 && tilt == -90) return 0;
  if (pan == 0 && tilt == 90) return kPosesPerSeries - 1;
  int t = -1, p = -1;
  for (int i = 1; i < 8; ++i) if (kHpidTilts[i] == tilt) t = i - 1;
  for (int i = 0; i < 13; ++i) if (kHpidPans[i] == pan) p = i;
  if (t < 0 || p < 0) return -1;
  return 1 + t * 13 + p;
}

void HpidPoseOfIndex(int index, int* tilt, int* pan) {
  CAMRL_CHECK(index >= 0 && index < kPosesPerSeries);
  if (index == 0 || index == kPosesPerSeries - 1) {
    *tilt = index == 0 ? -90 : 90;
    *pan = 0;
    return;
  }
  *tilt = kHpidTilts[1 + (index - 1) / 13];
  *pan = kHpidPans[(index - 1) % 13];
}

StatusOr<HpidName> ParseHpidFileName(const std::string& name) {
  std::string stem = name;
  for (const char* ext : {".jpg", ".txt"}) {
    if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ext) == 0) {
      stem.resize(stem.size() - 4);
      break;
    }
  }
  auto bad = [&](const std::string& why) {
    return InvalidArgumentError("bad HPID file name '" + name + "': " + why +
                                " (expected personNNSII<tilt><pan>, e.g. person01146+0+0.jpg)");
  };
  if (stem.compare(0, 6, "person") != 0) return bad("does not start with 'person'");
  HpidName n;
  if (!ParseDigits(stem, 6, 2, &n.person)) return bad("no two-digit person number");
  if (!ParseDigits(stem, 8, 1, &n.series)) return bad("no series digit");
  if (!ParseDigits(stem, 9, 2, &n.index)) return bad("no two-digit image index");
  size_t pos = 11;
  if (!ParseSigned(stem, &pos, &n.tilt)) return bad("no signed tilt");
  if (!ParseSigned(stem, &pos, &n.pan)) return bad("no signed pan");
  if (pos != stem.size()) return bad("trailing characters");
  if (n.person < 1 || n.person > kMaxPerson) return bad("person not in 01..15");
  if (n.series != 1 && n.series != 2) return bad("series not 1 or 2");
  int expected = HpidPoseIndex(n.tilt, n.pan);
  if (expected < 0) return bad("(tilt, pan) is not an HPID pose");
  if (expected != n.index) {
    return bad("image index " + std::to_string(n.index) + " does not match the pose (expected " +
               std::to_string(expected) + ")");
  }
  return n;
}

std::string HpidFileStem(const HpidName& n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "person%02d%d%02d%+d%+d", n.person, n.series, n.index, n.tilt,
                n.pan);
  return buf;
}

std::string HpidPersonDir(int person) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "Person%02d", person);
  return buf;
}

StatusOr<FaceBox> ParseHpidAnnotation(const std::string& text, const std::string& image_name) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  while (!lines.empty() && Trim(lines.back()).empty()) lines.pop_back();
  if (lines.size() != 7) {
    return InvalidArgumentError("expected 7 lines (name, blank, 'Face', cx, cy, w, h), found " +
                                std::to_string(lines.size()));
  }
  if (Trim(lines[0]) != image_name) {
    return InvalidArgumentError("line 1: names '" + Trim(lines[0]) + "', expected '" +
                                image_name + "'");
  }
  if (!Trim(lines[1]).empty()) return InvalidArgumentError("line 2: expected a blank line");
  if (Trim(lines[2]) != "Face") return InvalidArgumentError("line 3: expected 'Face'");
  int v[4];
  for (int i = 0; i < 4; ++i) {
    if (!ParseInt(lines[3 + i], &v[i])) {
      return InvalidArgumentError("line " + std::to_string(4 + i) + ": expected an integer, found '" +
                                  lines[3 + i] + "'");
    }
  }
  FaceBox box{v[0], v[1], v[2], v[3]};
  if (box.w <= 0 || box.h <= 0) return InvalidArgumentError("face box width/height not positive");
  if (box.cx < 0 || box.cx >= kHpidWidth || box.cy < 0 || box.cy >= kHpidHeight) {
    return InvalidArgumentError("face box centre (" + std::to_string(box.cx) + ", " +
                                std::to_string(box.cy) + ") outside the 384x288 image");
  }
  return box;
}

std::string FormatHpidAnnotation(const FaceBox& box, const std::string& image_name) {
  return image_name + "\n\nFace\n" + std::to_string(box.cx) + "\n" + std::to_string(box.cy) +
         "\n" + std::to_string(box.w) + "\n" + std::to_string(box.h) + "\n";
}

std::vector<int> DefaultTrainPersons() { return {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}; }
std::vector<int> DefaultTestPersons() { return {11, 12, 13, 14, 15}; }

StatusOr<std::vector<int>> ParsePersonList(const std::string& text) {
  bool seen[kMaxPerson + 1] = {};
  std::stringstream in(text);
  auto bad = [&](const std::string& why) {
    return InvalidArgumentError("bad person list '" + text + "': " + why +
                                " (expected e.g. 01-10 or 1,3,11-15)");
  };
  int count = 0;
  for (std::string item; std::getline(in, item, ',');) {
    item = Trim(item);
    size_t dash = item.find('-');
    int lo = 0, hi = 0;
    if (dash == std::string::npos) {
      if (!ParseInt(item, &lo) || item[0] == '-') return bad("'" + item + "' is not a person id");
      hi = lo;
    } else if (!ParseInt(item.substr(0, dash), &lo) || !ParseInt(item.substr(dash + 1), &hi) ||
               item.substr(dash + 1).find('-') != std::string::npos || item[0] == '-') {
      return bad("'" + item + "' is not a range");
    }
    if (lo < 1 || hi > kMaxPerson || lo > hi) return bad("'" + item + "' not within 1..15");
    for (int p = lo; p <= hi; ++p) {
      if (seen[p]) return bad("person " + std::to_string(p) + " repeated");
      seen[p] = true;
      ++count;
    }
  }
  if (count == 0) return bad("no persons");
  std::vector<int> out;
  for (int p = 1; p <= kMaxPerson; ++p) if (seen[p]) out.push_back(p);
  return out;
}

std::string FormatPersonList(const std::vector<int>& persons) {
  std::string out;
  char buf[16];
  for (size_t i = 0; i < persons.size();) {
    size_t j = i;
    while (j + 1 < persons.size() && persons[j + 1] == persons[j] + 1) ++j;
    if (!out.empty()) out += ",";
    if (j == i) std::snprintf(buf, sizeof buf, "%02d", persons[i]);
    else std::snprintf(buf, sizeof buf, "%02d-%02d", persons[i], persons[j]);
    out += buf;
    i = j + 1;
  }
  return out;
}

}  // namespace camrl::data
