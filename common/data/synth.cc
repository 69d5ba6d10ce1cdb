// The synthetic HPID: a small ray-caster of ellipsoids (orthographic camera looking along +z,
// image y pointing down) with Lambert shading, one identity per (seed, person).
#include "common/data/synth.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <opencv2/core.hpp>

#include "common/image/image_codec.h"

namespace camrl::data {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double Dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 Normalize(V3 a) { return (1.0 / std::sqrt(Dot(a, a))) * a; }

// Row-major 3x3 rotation.
struct M3 {
  double m[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  V3 operator*(V3 v) const {
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[3] * v.x + m[4] * v.y + m[5] * v.z,
            m[6] * v.x + m[7] * v.y + m[8] * v.z};
  }
  M3 operator*(const M3& o) const {
    M3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        r.m[3 * i + j] = m[3 * i] * o.m[j] + m[3 * i + 1] * o.m[3 + j] + m[3 * i + 2] * o.m[6 + j];
    return r;
  }
  M3 T() const { return {{m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]}}; }
};
M3 RotX(double a) { return {{1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)}}; }
M3 RotY(double a) { return {{std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)}}; }
M3 RotZ(double a) { return {{std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1}}; }

// Deterministic per-identity random numbers.
struct Rand {
  std::uint64_t s;
  std::uint64_t Next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double U(double lo, double hi) { return lo + (hi - lo) * ((Next() >> 11) * (1.0 / 9007199254740992.0)); }
  int I(int n) { return static_cast<int>(U(0, n)); }
};

double Hash01(std::uint64_t a) {
  Rand r{a};
  return r.U(0, 1);
}
// Smooth value noise in [0, 1] (for skin, hair and background texture).
double Noise(double x, double y, std::uint64_t seed) {
  double fx = std::floor(x), fy = std::floor(y);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  auto h = [&](double i, double j) {
    return Hash01(seed ^ (static_cast<std::uint64_t>(i + 4096) * 73856093ull) ^
                  (static_cast<std::uint64_t>(j + 4096) * 19349663ull));
  };
  double a = h(fx, fy), b = h(fx + 1, fy), c = h(fx, fy + 1), d = h(fx + 1, fy + 1);
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

using Color = std::array<double, 3>;  // B, G, R in 0..255

enum Material { kSkin, kHair, kEye, kBrow, kLip, kShirt, kNeck };

struct Part {
  Material material;
  V3 centre;        // head-local (attached) or world (detached), pixels
  V3 radii;         // pixels
  M3 orientation;   // extra local rotation of the part
  bool attached;    // moves with the head
  bool face;        // counts towards the face box
};

struct Identity {
  double head = 56;  // skull half-width in px
  double sx = 0.92, sy = 1.2, sz = 1.02;
  double jaw_w = 0.8, jaw_y = 0.45;
  double eye_dx = 0.36, eye_y = -0.08, eye_r = 0.15;
  double brow_y = -0.33, brow_t = 0.05, brow_tilt = 0.1;
  double nose_len = 0.26, nose_w = 0.11, nose_z = 0.2;
  double mouth_w = 0.26, mouth_y = 0.55;
  double ear_size = 1.0;
  int hair_style = 0;  // 0 short, 1 long, 2 receding, 3 cap-like, 4 bald
  double hairline = -0.5;
  bool beard = false;
  Color skin, hair, iris, lip, shirt, bg, bg2;
  V3 light;
  double ambient = 0.4;
  double cx = 192, cy = 130;
  std::uint64_t tex_seed = 0;
};

Identity MakeIdentity(std::uint64_t seed, int person, int series) {
  Rand r{seed * 1000003ull + static_cast<std::uint64_t>(person) * 7919ull};
  Identity id;
  id.head = r.U(64, 78);
  id.sx = r.U(0.85, 1.0);
  id.sy = r.U(1.08, 1.2);
  id.sz = r.U(0.98, 1.1);
  id.jaw_w = r.U(0.65, 0.9);
  id.jaw_y = r.U(0.3, 0.4);
  id.eye_dx = r.U(0.32, 0.4);
  id.eye_y = r.U(-0.14, -0.02);
  id.eye_r = r.U(0.13, 0.17);
  id.brow_y = id.eye_y - r.U(0.2, 0.28);
  id.brow_t = r.U(0.035, 0.07);
  id.brow_tilt = r.U(-0.15, 0.25);
  id.nose_len = r.U(0.2, 0.32);
  id.nose_w = r.U(0.09, 0.14);
  id.nose_z = r.U(0.15, 0.26);
  id.mouth_w = r.U(0.2, 0.3);
  id.mouth_y = r.U(0.5, 0.58);
  id.ear_size = r.U(0.85, 1.15);
  id.hair_style = r.I(5);
  id.hairline = r.U(-0.62, -0.42);
  id.beard = r.U(0, 1) < 0.2;
  // Skin from light to dark (B, G, R), with a warm/cool tint.
  double tone = r.U(0, 1);
  Color light_skin{150, 180, 225}, dark_skin{45, 70, 110};
  for (int c = 0; c < 3; ++c) id.skin[c] = light_skin[c] * (1 - tone) + dark_skin[c] * tone + r.U(-10, 10);
  static const Color hairs[] = {{20, 20, 25}, {30, 45, 70}, {50, 80, 120}, {90, 150, 200},
                                {40, 60, 140}, {150, 150, 155}, {15, 25, 40}};
  id.hair = hairs[r.I(7)];
  static const Color irises[] = {{30, 50, 80}, {140, 100, 50}, {70, 120, 70}, {50, 90, 110}, {25, 30, 40}};
  id.iris = irises[r.I(5)];
  id.lip = {id.skin[0] * 0.55, id.skin[1] * 0.5, std::min(255.0, id.skin[2] * 0.85 + 15)};
  id.shirt = {r.U(20, 230), r.U(20, 230), r.U(20, 230)};
  double base = r.U(140, 235);
  id.bg = {base + r.U(-25, 25), base + r.U(-25, 25), base + r.U(-25, 25)};
  id.bg2 = {id.bg[0] * r.U(0.8, 1.05), id.bg[1] * r.U(0.8, 1.05), id.bg[2] * r.U(0.8, 1.05)};
  id.light = Normalize({r.U(-0.7, 0.7), r.U(-0.8, -0.2), -1.0});
  id.ambient = r.U(0.3, 0.5);
  id.cx = 192 + r.U(-25, 25);
  id.cy = 128 + r.U(-12, 12);
  id.tex_seed = r.Next();
  if (series == 2) {  // the same person on another day: light and position move a little
    Rand s{r.Next()};
    id.light = Normalize(id.light + V3{s.U(-0.25, 0.25), s.U(-0.15, 0.15), 0});
    id.ambient = std::clamp(id.ambient + s.U(-0.06, 0.06), 0.25, 0.55);
    id.cx += s.U(-10, 10);
    id.cy += s.U(-6, 6);
    for (double& c : id.bg) c = std::clamp(c * s.U(0.92, 1.06), 0.0, 255.0);
  }
  return id;
}

std::vector<Part> MakeParts(const Identity& id) {
  const double R = id.head;
  std::vector<Part> p;
  auto add = [&](Material m, V3 c, V3 r, bool face, M3 o = M3()) {
    p.push_back({m, R * c, R * r, o, true, face});
  };
  add(kSkin, {0, -0.1, 0}, {id.sx, id.sy, id.sz}, true);                            // skull + face
  add(kSkin, {0, id.jaw_y, -0.2}, {id.jaw_w, 0.66, 0.76}, true);                    // jaw, chin
  add(kHair, {0, -0.16, 0.04}, {id.sx * 1.07, id.sy * 1.05, id.sz * 1.08}, false);  // hair shell
  for (int side : {-1, 1}) {
    add(kEye, {side * id.eye_dx, id.eye_y, -0.84 * id.sz}, {id.eye_r, id.eye_r * 0.8, id.eye_r}, true);
    add(kBrow, {side * id.eye_dx, id.brow_y, -0.88 * id.sz}, {0.22, id.brow_t, 0.1}, true,
        RotZ(-side * id.brow_tilt));
    add(kSkin, {side * 0.97 * id.sx, 0.08, 0.08}, {0.11 * id.ear_size, 0.26 * id.ear_size, 0.17}, false);
  }
  add(kSkin, {0, 0.14, -1.0 * id.sz + 0.05}, {id.nose_w, id.nose_len, id.nose_z}, true, RotX(0.25));
  add(kLip, {0, id.mouth_y, -0.9}, {id.mouth_w, 0.06, 0.1}, true);
  // Neck and shoulders do not turn with the head.
  p.push_back({kNeck, {0, 1.15 * R, 0.15 * R}, {0.5 * R, 0.85 * R, 0.5 * R}, M3(), false, false});
  p.push_back({kShirt, {0, 2.75 * R, 0.35 * R}, {2.5 * R, 1.05 * R, 1.2 * R}, M3(), false, false});
  return p;
}

// Hair covers the hair shell where the style says; elsewhere the shell is transparent.
bool IsHair(const Identity& id, V3 q /* unit-sphere coordinates of the shell */) {
  switch (id.hair_style) {
    case 0:  // short
      return q.y < id.hairline || q.z > 0.1 || (q.y < 0.05 && std::abs(q.x) > 0.82 && q.z > -0.3);
    case 1:  // long, covering the ears
      return q.y < id.hairline || (q.z > 0.05 && q.y < 0.85) ||
             (std::abs(q.x) > 0.8 && q.y < 0.45 && q.z > -0.35);
    case 2:  // receding, M-shaped hairline
      return q.y < id.hairline - 0.22 + 0.35 * q.x * q.x || q.z > 0.3;
    case 3:  // fringe
      return q.y < id.hairline + 0.12 || q.z > 0.0;
    default:  // bald on top, hair at the back
      return q.z > 0.45 && q.y > -0.3 && q.y < 0.6;
  }
}

}  // namespace

SynthImage RenderSyntheticPose(std::uint64_t seed, int person, int series, int tilt, int pan) {
  const Identity id = MakeIdentity(seed, person, series);
  std::vector<Part> parts = MakeParts(id);
  // Head rotation: pitch (tilt > 0 looks up) then yaw (pan < 0 turns the face to image-right).
  // HPID's +-90 tilt is as far as a neck goes, not a full quarter turn.
  double tilt_rad = (std::abs(tilt) == 90 ? (tilt > 0 ? 78 : -78) : tilt) * kPi / 180;
  const M3 head = RotY(pan * kPi / 180) * RotX(-tilt_rad);
  const V3 centre{id.cx, id.cy, 0};

  struct Prepared {
    V3 c;        // world centre
    M3 inv;      // world -> unit-sphere frame (rotation part)
    V3 inv_r;    // 1 / radii
    M3 to_world; // part frame -> world rotation
    double bound2;  // squared radius of the part's bounding circle in the image
  };
  std::vector<Prepared> prep;
  for (const Part& part : parts) {
    M3 rot = part.attached ? head * part.orientation : part.orientation;
    V3 c = part.attached ? centre + head * part.centre : centre + part.centre;
    double r = std::max({part.radii.x, part.radii.y, part.radii.z}) + 1;
    prep.push_back({c, rot.T(), {1 / part.radii.x, 1 / part.radii.y, 1 / part.radii.z}, rot, r * r});
  }

  SynthImage out;
  out.bgr.resize(static_cast<std::size_t>(kHpidWidth) * kHpidHeight * 3);
  int bx0 = kHpidWidth, by0 = kHpidHeight, bx1 = -1, by1 = -1;
  for (int py = 0; py < kHpidHeight; ++py) {
    for (int px = 0; px < kHpidWidth; ++px) {
      double best_t = 1e30;
      int best = -1;
      V3 best_q;
      for (size_t k = 0; k < parts.size(); ++k) {
        const Prepared& pr = prep[k];
        const double ex = px + 0.5 - pr.c.x, ey = py + 0.5 - pr.c.y;
        if (ex * ex + ey * ey > pr.bound2) continue;
        V3 o = pr.inv * (V3{px + 0.5, py + 0.5, -1000} - pr.c);
        V3 d = pr.inv * V3{0, 0, 1};
        o = {o.x * pr.inv_r.x, o.y * pr.inv_r.y, o.z * pr.inv_r.z};
        d = {d.x * pr.inv_r.x, d.y * pr.inv_r.y, d.z * pr.inv_r.z};
        double a = Dot(d, d), b = 2 * Dot(o, d), c = Dot(o, o) - 1;
        double disc = b * b - 4 * a * c;
        if (disc < 0) continue;
        double sq = std::sqrt(disc);
        for (double t : {(-b - sq) / (2 * a), (-b + sq) / (2 * a)}) {
          if (t >= best_t) break;
          V3 q = o + t * d;
          if (parts[k].material == kHair && !IsHair(id, q)) continue;
          if (parts[k].material != kHair && t != (-b - sq) / (2 * a)) break;  // solids: entry only
          best_t = t;
          best = static_cast<int>(k);
          best_q = q;
          break;
        }
      }
      Color col;
      std::uint8_t* dst = &out.bgr[(static_cast<std::size_t>(py) * kHpidWidth + px) * 3];
      if (best < 0) {
        double g = static_cast<double>(py) / kHpidHeight;
        double n = Noise(px / 40.0, py / 40.0, id.tex_seed) - 0.5;
        for (int c = 0; c < 3; ++c) col[c] = id.bg[c] * (1 - g) + id.bg2[c] * g + 12 * n;
      } else {
        const Part& part = parts[best];
        const Prepared& pr = prep[best];
        // Normal of the ellipsoid at q: gradient in the part frame, rotated to world.
        V3 nl{best_q.x * pr.inv_r.x, best_q.y * pr.inv_r.y, best_q.z * pr.inv_r.z};
        V3 n = Normalize(pr.to_world * nl);
        double diffuse = std::max(0.0, Dot(n, id.light));
        double shade = id.ambient + (1 - id.ambient) * diffuse;
        double spec = std::pow(std::max(0.0, -(2 * Dot(n, id.light) * n - id.light).z), 20) * (diffuse > 0);
        double tex = Noise(px / 3.0, py / 3.0, id.tex_seed + best) - 0.5;
        Color albedo = id.skin;
        double gloss = 0.12;
        switch (part.material) {
          case kHair: case kBrow: albedo = id.hair; gloss = 0.2; tex *= 3; break;
          case kLip: albedo = id.lip; gloss = 0.25; break;
          case kShirt: albedo = id.shirt; gloss = 0.02; break;
          case kNeck: albedo = {id.skin[0] * 0.85, id.skin[1] * 0.85, id.skin[2] * 0.88}; break;
          case kEye: {
            // The iris looks along the part's -z axis (the head's forward direction).
            double facing = -best_q.z;
            albedo = facing > 0.95 ? Color{20, 20, 20} : facing > 0.8 ? id.iris : Color{200, 205, 212};
            gloss = 0.6;
            break;
          }
          default:
            if (id.beard && best == 1 && best_q.y > 0.15 && best_q.z < 0.3) {
              albedo = {id.hair[0] * 0.9 + 20, id.hair[1] * 0.9 + 20, id.hair[2] * 0.9 + 20};
            }
            break;
        }
        for (int c = 0; c < 3; ++c) col[c] = albedo[c] * shade * (1 + 0.08 * tex) + 255 * gloss * spec;
        if (part.face) {
          // The face box covers the front of the head from the brows to the chin, not the
          // hair, ears or neck: skull/jaw skin counts only on the head's front.
          V3 local = head.T() * (V3{px + 0.5, py + 0.5, -1000 + best_t} - centre);
          bool front = best > 1 || local.z < -0.3 * id.head;
          if (front && local.y > (id.brow_y - 0.32) * id.head) {
            bx0 = std::min(bx0, px); bx1 = std::max(bx1, px);
            by0 = std::min(by0, py); by1 = std::max(by1, py);
          }
        }
      }
      for (int c = 0; c < 3; ++c) dst[c] = static_cast<std::uint8_t>(std::clamp(col[c], 0.0, 255.0));
    }
  }
  if (bx1 < 0) { bx0 = static_cast<int>(id.cx) - 30; bx1 = bx0 + 60; by0 = static_cast<int>(id.cy) - 30; by1 = by0 + 60; }
  out.box = {(bx0 + bx1 + 1) / 2, (by0 + by1 + 1) / 2, bx1 - bx0 + 1, by1 - by0 + 1};
  return out;
}

Status WriteSyntheticHpid(const std::string& out_dir, const SynthOptions& options) {
  if (options.persons < 1 || options.persons > kMaxPerson) {
    return InvalidArgumentError("--persons must be in 1..15, got " + std::to_string(options.persons));
  }
  if (options.threads < 1) return InvalidArgumentError("synth threads must be >= 1");
  namespace fs = std::filesystem;
  std::error_code ec;
  for (int person = 1; person <= options.persons; ++person) {
    fs::create_directories(fs::path(out_dir) / HpidPersonDir(person), ec);
    if (ec) return InvalidArgumentError(out_dir + ": cannot create " + HpidPersonDir(person) + ": " + ec.message());
  }
  const int jobs = options.persons * 2 * kPosesPerSeries;
  std::vector<Status> results(jobs);
  std::atomic<int> written{0};
  auto work = [&](int t) {
    for (int j = t; j < jobs; j += options.threads) {
      HpidName n;
      n.person = 1 + j / (2 * kPosesPerSeries);
      n.series = 1 + (j / kPosesPerSeries) % 2;
      n.index = j % kPosesPerSeries;
      HpidPoseOfIndex(n.index, &n.tilt, &n.pan);
      SynthImage img = RenderSyntheticPose(options.seed, n.person, n.series, n.tilt, n.pan);
      cv::Mat mat(kHpidHeight, kHpidWidth, CV_8UC3, img.bgr.data());
      StatusOr<std::string> jpg = image::EncodeJpeg(mat, options.jpeg_quality);
      if (!jpg.ok()) {
        results[j] = jpg.status();
        continue;
      }
      const std::string stem = HpidFileStem(n);
      const fs::path base = fs::path(out_dir) / HpidPersonDir(n.person) / stem;
      std::ofstream jf(base.string() + ".jpg", std::ios::binary);
      jf.write(jpg->data(), static_cast<std::streamsize>(jpg->size()));
      std::ofstream tf(base.string() + ".txt");
      tf << FormatHpidAnnotation(img.box, stem + ".jpg");
      if (!jf || !tf) results[j] = InvalidArgumentError(base.string() + ": cannot write");
      const int done = written.fetch_add(1) + 1;
      if (t == 0 && options.on_progress) options.on_progress(done, jobs);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < options.threads; ++t) threads.emplace_back(work, t);
  work(0);
  for (auto& th : threads) th.join();
  for (const Status& s : results) CAMRL_RETURN_IF_ERROR(s);
  return Status::Ok();
}

}  // namespace camrl::data
