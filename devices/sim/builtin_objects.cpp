#include "devices/sim/builtin_objects.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "engine/util/hash.h"

namespace saccade::sim {
namespace {

constexpr double kTexelsPerMetre = 2600.0;  // foveal camera (1600 px/m at 1 m) seen from ~0.6 m
constexpr double kPi = 3.14159265358979323846;

enum class Shape { kBox, kCan, kBottle };

struct Spec {
  std::string name;
  Shape shape;
  double a, b, c;  // box: size x, y, z; can/bottle: radius, height, unused
  cv::Scalar base, accent1, accent2, ink;
  std::string brand, product;
};

const std::vector<Spec>& Specs() {
  static const std::vector<Spec> specs = {
      {"cereal_box",
       Shape::kBox,
       0.07,
       0.19,
       0.28,
       {40, 170, 250},
       {30, 40, 200},
       {240, 240, 240},
       {20, 20, 120},
       "CRUNCHOS",
       "honey oat flakes"},
      {"tea_box",
       Shape::kBox,
       0.07,
       0.14,
       0.07,
       {60, 120, 30},
       {200, 230, 240},
       {20, 60, 160},
       {250, 250, 250},
       "EARL TEA",
       "20 bags bergamot"},
      {"cracker_pack",
       Shape::kBox,
       0.06,
       0.16,
       0.21,
       {30, 30, 190},
       {60, 220, 250},
       {250, 250, 250},
       {250, 250, 250},
       "CRISPA",
       "salted crackers"},
      {"rice_box",
       Shape::kBox,
       0.08,
       0.12,
       0.18,
       {210, 210, 230},
       {30, 120, 40},
       {20, 140, 230},
       {40, 40, 40},
       "RISO",
       "long grain rice 1kg"},
      {"milk_carton",
       Shape::kBox,
       0.07,
       0.07,
       0.20,
       {250, 250, 250},
       {200, 100, 20},
       {50, 160, 60},
       {140, 60, 10},
       "MOO",
       "fresh whole milk"},
      {"tissue_box",
       Shape::kBox,
       0.11,
       0.22,
       0.10,
       {180, 120, 200},
       {250, 220, 240},
       {90, 40, 120},
       {250, 250, 250},
       "SOFTY",
       "3-ply tissues 90"},
      {"soup_can",
       Shape::kCan,
       0.034,
       0.10,
       0,
       {40, 40, 200},
       {240, 240, 240},
       {30, 160, 230},
       {250, 250, 250},
       "SOUPER",
       "tomato soup"},
      {"coffee_can",
       Shape::kCan,
       0.05,
       0.14,
       0,
       {30, 50, 90},
       {40, 170, 220},
       {230, 230, 230},
       {200, 230, 250},
       "JAVA",
       "dark roast ground"},
      {"tuna_can",
       Shape::kCan,
       0.043,
       0.035,
       0,
       {200, 120, 30},
       {240, 240, 240},
       {30, 200, 240},
       {250, 250, 250},
       "NEPTUN",
       "tuna in oil"},
      {"beans_can",
       Shape::kCan,
       0.038,
       0.11,
       0,
       {50, 140, 60},
       {40, 200, 240},
       {30, 60, 160},
       {250, 250, 250},
       "BEANZ",
       "baked beans"},
      {"juice_bottle",
       Shape::kBottle,
       0.04,
       0.24,
       0,
       {30, 150, 240},
       {40, 200, 60},
       {250, 250, 250},
       {30, 30, 30},
       "ORANJO",
       "orange juice 1l"},
      {"shampoo_bottle",
       Shape::kBottle,
       0.03,
       0.20,
       0,
       {200, 160, 40},
       {250, 250, 250},
       {120, 40, 30},
       {250, 250, 250},
       "AQUALUX",
       "mild shampoo"},
      {"water_bottle",
       Shape::kBottle,
       0.033,
       0.22,
       0,
       {230, 200, 150},
       {200, 90, 20},
       {250, 250, 250},
       {120, 50, 10},
       "GLACIA",
       "spring water"},
  };
  return specs;
}

cv::Scalar Mix(const cv::Scalar& a, const cv::Scalar& b, double t) { return a * (1 - t) + b * t; }

// The textures must be the same whichever compiler built the simulator, and the order in which a
// call's arguments are evaluated is unspecified (GCC and clang differ): each draw is a statement
// of its own, the last coordinate or channel first.

/// A point of [x0, x1) x [y0, y1).
cv::Point RandomPoint(cv::RNG& rng, int x0, int x1, int y0, int y1) {
  const int y = rng.uniform(y0, y1);
  const int x = rng.uniform(x0, x1);
  return {x, y};
}

/// A colour with each channel in [lo, hi).
cv::Scalar RandomColour(cv::RNG& rng, int lo, int hi) {
  const int c2 = rng.uniform(lo, hi);
  const int c1 = rng.uniform(lo, hi);
  const int c0 = rng.uniform(lo, hi);
  return {static_cast<double>(c0), static_cast<double>(c1), static_cast<double>(c2)};
}

/// A packaging label of the given pixel size: deterministic from the seed.
cv::Mat DrawLabel(cv::Size size, const Spec& spec, unsigned seed, bool with_text = true) {
  cv::RNG rng(seed);
  cv::Mat img(size, CV_8UC3, spec.base);
  const int w = size.width, h = size.height, m = std::min(w, h);
  // Photo-like region: smooth coloured blobs (blurred noise), gives blob and MSER features.
  {
    cv::Mat noise(std::max(4, h / 24), std::max(4, w / 24), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
    cv::Mat blobs;
    cv::resize(noise, blobs, size, 0, 0, cv::INTER_CUBIC);
    cv::GaussianBlur(blobs, blobs, cv::Size(0, 0), m / 40.0 + 1);
    const cv::Rect region(w / 10 + rng.uniform(0, std::max(1, w / 5)), h / 2, w / 2, h / 3);
    const cv::Rect r = region & cv::Rect(0, 0, w, h);
    cv::addWeighted(img(r), 0.35, blobs(r), 0.65, 0, img(r));
  }
  // Colour bands.
  for (int i = 0; i < 3; ++i) {
    const int y = rng.uniform(0, h);
    const int t = rng.uniform(std::max(2, h / 40), std::max(3, h / 10));
    cv::rectangle(img, {0, y}, {w, y + t}, i % 2 ? spec.accent1 : spec.accent2, cv::FILLED);
  }
  // Logo: concentric rings and a star.
  {
    const cv::Point c = RandomPoint(rng, w / 5, std::max(w / 5 + 1, 4 * w / 5), h / 8, std::max(h / 8 + 1, h / 3));
    const int r = std::max(3, m / 7);
    cv::circle(img, c, r, spec.accent1, cv::FILLED, cv::LINE_AA);
    cv::circle(img, c, r * 2 / 3, spec.accent2, std::max(1, r / 6), cv::LINE_AA);
    std::vector<cv::Point> star;
    const int points = 5 + static_cast<int>(rng.uniform(0, 3));
    for (int k = 0; k < 2 * points; ++k) {
      const double a = kPi * k / points + rng.uniform(0.0, 0.1);
      const double rr = (k % 2 ? 0.25 : 0.55) * r;
      star.emplace_back(c.x + static_cast<int>(rr * std::cos(a)), c.y + static_cast<int>(rr * std::sin(a)));
    }
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{star}, spec.ink, cv::LINE_AA);
  }
  // Scattered small shapes of varied colour.
  for (int i = 0; i < 14; ++i) {
    const cv::Point p = RandomPoint(rng, 0, w, 0, h);
    const int r = rng.uniform(std::max(2, m / 60), std::max(3, m / 18));
    const cv::Scalar col = Mix(spec.accent1, spec.ink, rng.uniform(0.0, 1.0));
    if (i % 3 == 0) {
      cv::circle(img, p, r, col, cv::FILLED, cv::LINE_AA);
    } else if (i % 3 == 1) {
      cv::rectangle(img, p, p + cv::Point(r, r * 2 / 3), col, cv::FILLED);
    } else {
      cv::line(img, p, p + RandomPoint(rng, -2 * r, 2 * r, -2 * r, 2 * r), col, std::max(1, r / 4), cv::LINE_AA);
    }
  }
  if (with_text) {
    // Brand name, fitted to the width.
    const int font = cv::FONT_HERSHEY_TRIPLEX;
    int base = 0;
    const cv::Size unit = cv::getTextSize(spec.brand, font, 1.0, 2, &base);
    const double scale = std::max(0.3, 0.8 * w / unit.width);
    const int thick = std::max(1, static_cast<int>(scale * 2));
    const cv::Size ts = cv::getTextSize(spec.brand, font, scale, thick, &base);
    const cv::Point org((w - ts.width) / 2, h / 3 + ts.height / 2);
    cv::putText(img, spec.brand, org + cv::Point(thick, thick), font, scale, spec.accent2, thick, cv::LINE_AA);
    cv::putText(img, spec.brand, org, font, scale, spec.ink, thick, cv::LINE_AA);
    // Product line and small print.
    const double small =
        std::max(0.25, 0.5 * w / cv::getTextSize(spec.product, cv::FONT_HERSHEY_SIMPLEX, 1.0, 1, &base).width);
    cv::putText(img, spec.product, {w / 10, org.y + ts.height}, cv::FONT_HERSHEY_SIMPLEX, small, spec.ink,
                std::max(1, static_cast<int>(small * 1.5)), cv::LINE_AA);
    static const char* kWords[] = {"net wt",  "best before", "ingredients", "per 100g", "energy",     "kcal",
                                   "protein", "fat",         "store dry",   "recycle",  "made in EU", "lot"};
    const double tiny = std::max(0.25, m / 500.0);
    for (int line = 0; line < 6; ++line) {
      std::string text = kWords[rng.uniform(0, 12)];
      text += " " + std::to_string(rng.uniform(10, 999));
      const cv::Point p = RandomPoint(rng, 0, std::max(1, w / 2), h / 2, h);
      cv::putText(img, text, p, cv::FONT_HERSHEY_PLAIN, tiny * 1.6, spec.ink, 1, cv::LINE_AA);
    }
    // Barcode.
    const int bw = std::max(8, w / 5), bh = std::max(6, h / 10);
    const cv::Point bc(w - bw - w / 12, h - bh - h / 14);
    cv::rectangle(img, bc - cv::Point(3, 3), bc + cv::Point(bw + 3, bh + 3), {255, 255, 255}, cv::FILLED);
    for (int x = 0; x < bw;) {
      const int bar = rng.uniform(1, std::max(2, bw / 25));
      if (rng.uniform(0, 2))
        cv::rectangle(img, bc + cv::Point(x, 0), bc + cv::Point(x + bar - 1, bh), {0, 0, 0}, cv::FILLED);
      x += bar + rng.uniform(1, std::max(2, bw / 30));
    }
  }
  return img;
}

cv::Size PixelSize(double width_m, double height_m) {
  return {std::max(16, static_cast<int>(std::lround(width_m * kTexelsPerMetre))),
          std::max(16, static_cast<int>(std::lround(height_m * kTexelsPerMetre)))};
}

/// Packs images into one atlas row by row; returns the atlas and each image's rectangle.
cv::Mat Pack(const std::vector<cv::Mat>& images, std::vector<cv::Rect>& rects) {
  int width = 0;
  for (const auto& im : images) width = std::max(width, im.cols);
  width = std::max(width, 512);
  rects.clear();
  int x = 0, y = 0, row_h = 0;
  for (const auto& im : images) {
    if (x + im.cols > width) {
      x = 0;
      y += row_h + 2;
      row_h = 0;
    }
    rects.emplace_back(x, y, im.cols, im.rows);
    x += im.cols + 2;
    row_h = std::max(row_h, im.rows);
  }
  cv::Mat atlas(y + row_h, width, CV_8UC3, cv::Scalar(128, 128, 128));
  for (size_t i = 0; i < images.size(); ++i) images[i].copyTo(atlas(rects[i]));
  return atlas;
}

/// Texture coordinate (bottom-left origin) of point (s, t) in [0,1]^2 of a rectangle of the atlas,
/// s to the right, t up, with a half-texel inset so that sampling stays inside the rectangle.
Eigen::Vector2f Uv(const cv::Rect& r, const cv::Size& atlas, double s, double t) {
  const double x = r.x + 0.5 + s * (r.width - 1.0);
  const double y = r.y + 0.5 + (1.0 - t) * (r.height - 1.0);
  return {static_cast<float>(x / atlas.width), static_cast<float>(1.0 - y / atlas.height)};
}

void AddQuad(TexturedMesh& mesh, const Eigen::Vector3f& centre, const Eigen::Vector3f& right, const Eigen::Vector3f& up,
             float half_w, float half_h, const cv::Rect& rect, const cv::Size& atlas) {
  const Eigen::Vector3f normal = right.cross(up).normalized();
  const auto base = static_cast<uint32_t>(mesh.positions.size());
  const double st[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const auto& c : st) {
    mesh.positions.push_back(centre + right * static_cast<float>((2 * c[0] - 1) * half_w) +
                             up * static_cast<float>((2 * c[1] - 1) * half_h));
    mesh.normals.push_back(normal);
    mesh.uvs.push_back(Uv(rect, atlas, c[0], c[1]));
  }
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
}

TexturedMesh MakeBox(const Spec& s, unsigned seed) {
  const float sx = static_cast<float>(s.a), sy = static_cast<float>(s.b), sz = static_cast<float>(s.c);
  const Eigen::Vector3f X = Eigen::Vector3f::UnitX(), Y = Eigen::Vector3f::UnitY(), Z = Eigen::Vector3f::UnitZ();
  struct Face {
    Eigen::Vector3f centre, right, up;
    float w, h;
    bool text;
  };
  // right = up x normal, so each face reads correctly from outside.
  const std::vector<Face> faces = {
      {{sx / 2, 0, sz / 2}, Y, Z, sy, sz, true},    // +x (front)
      {{-sx / 2, 0, sz / 2}, -Y, Z, sy, sz, true},  // -x (back)
      {{0, sy / 2, sz / 2}, -X, Z, sx, sz, true},   // +y
      {{0, -sy / 2, sz / 2}, X, Z, sx, sz, true},   // -y
      {{0, 0, sz}, -Y, X, sy, sx, true},            // top
      {{0, 0, 0}, Y, X, sy, sx, false},             // bottom
  };
  std::vector<cv::Mat> labels;
  for (size_t i = 0; i < faces.size(); ++i) {
    labels.push_back(
        DrawLabel(PixelSize(faces[i].w, faces[i].h), s, seed + static_cast<unsigned>(i) * 7919u, faces[i].text));
  }
  std::vector<cv::Rect> rects;
  TexturedMesh mesh;
  mesh.texture = Pack(labels, rects);
  for (size_t i = 0; i < faces.size(); ++i) {
    AddQuad(mesh, faces[i].centre, faces[i].right, faces[i].up, faces[i].w / 2, faces[i].h / 2, rects[i],
            mesh.texture.size());
  }
  return mesh;
}

/// A surface of revolution about z through profile points (radius, z), with flat discs closing
/// the bottom and the top. The side texture wraps once around; `side` is its atlas rectangle.
TexturedMesh MakeLathe(const std::vector<std::pair<double, double>>& profile, const cv::Mat& side_label,
                       const cv::Mat& cap_label, const cv::Mat& bottom_label) {
  constexpr int kSegments = 72;
  std::vector<cv::Rect> rects;
  TexturedMesh mesh;
  mesh.texture = Pack({side_label, cap_label, bottom_label}, rects);
  const cv::Size atlas = mesh.texture.size();
  const double height = profile.back().second;
  // Side rings (seam duplicated so that u runs 0..1).
  const auto ring0 = static_cast<uint32_t>(mesh.positions.size());
  for (size_t p = 0; p < profile.size(); ++p) {
    const auto [r, z] = profile[p];
    for (int k = 0; k <= kSegments; ++k) {
      const double a = 2 * kPi * k / kSegments;
      mesh.positions.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                                  static_cast<float>(z));
      mesh.uvs.push_back(Uv(rects[0], atlas, static_cast<double>(k) / kSegments, z / height));
      mesh.normals.emplace_back(0, 0, 1);
    }
  }
  for (size_t p = 0; p + 1 < profile.size(); ++p) {
    for (int k = 0; k < kSegments; ++k) {
      const uint32_t a = ring0 + static_cast<uint32_t>(p * (kSegments + 1) + k);
      const uint32_t b = a + kSegments + 1;
      mesh.triangles.push_back({a, a + 1, b + 1});
      mesh.triangles.push_back({a, b + 1, b});
    }
  }
  // Smooth side normals from the profile: perpendicular to the profile's tangent.
  for (size_t p = 0; p < profile.size(); ++p) {
    const auto& lo = profile[p == 0 ? 0 : p - 1];
    const auto& hi = profile[std::min(p + 1, profile.size() - 1)];
    const double dr = hi.first - lo.first, dz = hi.second - lo.second;
    const double len = std::hypot(dr, dz);
    const double nr = len > 0 ? dz / len : 1.0, nz = len > 0 ? -dr / len : 0.0;
    for (int k = 0; k <= kSegments; ++k) {
      const double a = 2 * kPi * k / kSegments;
      mesh.normals[ring0 + p * (kSegments + 1) + static_cast<size_t>(k)] = Eigen::Vector3f(
          static_cast<float>(nr * std::cos(a)), static_cast<float>(nr * std::sin(a)), static_cast<float>(nz));
    }
  }
  // Discs.
  auto disc = [&](double r, double z, bool top, const cv::Rect& rect) {
    const auto centre = static_cast<uint32_t>(mesh.positions.size());
    const Eigen::Vector3f n(0, 0, top ? 1.f : -1.f);
    mesh.positions.emplace_back(0.f, 0.f, static_cast<float>(z));
    mesh.normals.push_back(n);
    mesh.uvs.push_back(Uv(rect, atlas, 0.5, 0.5));
    for (int k = 0; k < kSegments; ++k) {
      const double a = 2 * kPi * k / kSegments;
      mesh.positions.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                                  static_cast<float>(z));
      mesh.normals.push_back(n);
      mesh.uvs.push_back(Uv(rect, atlas, 0.5 + 0.5 * std::cos(a), 0.5 + 0.5 * std::sin(a)));
    }
    for (int k = 0; k < kSegments; ++k) {
      const uint32_t a = centre + 1 + static_cast<uint32_t>(k);
      const uint32_t b = centre + 1 + static_cast<uint32_t>((k + 1) % kSegments);
      if (top) {
        mesh.triangles.push_back({centre, a, b});
      } else {
        mesh.triangles.push_back({centre, b, a});
      }
    }
  };
  disc(profile.front().first, profile.front().second, false, rects[2]);
  disc(profile.back().first, profile.back().second, true, rects[1]);
  return mesh;
}

cv::Mat DrawLid(int size, const cv::Scalar& colour, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat img(size, size, CV_8UC3, colour);
  const cv::Point c(size / 2, size / 2);
  for (int r = size / 2; r > 2; r -= std::max(2, size / 14)) {
    cv::circle(img, c, r, colour * (0.7 + 0.3 * rng.uniform(0.0, 1.0)), std::max(1, size / 40), cv::LINE_AA);
  }
  cv::putText(img, std::to_string(rng.uniform(100, 999)), {size / 3, size / 2}, cv::FONT_HERSHEY_PLAIN,
              std::max(0.4, size / 160.0), {30, 30, 30}, 1, cv::LINE_AA);
  return img;
}

TexturedMesh MakeCan(const Spec& s, unsigned seed) {
  const double r = s.a, h = s.b;
  const cv::Mat side = DrawLabel(PixelSize(2 * kPi * r, h), s, seed);
  const cv::Mat lid = DrawLid(PixelSize(2 * r, 2 * r).width, {185, 185, 190}, seed + 1);
  const cv::Mat bottom = DrawLid(PixelSize(2 * r, 2 * r).width, {160, 160, 165}, seed + 2);
  return MakeLathe({{r, 0.0}, {r, h}}, side, lid, bottom);
}

TexturedMesh MakeBottle(const Spec& s, unsigned seed) {
  const double r = s.a, h = s.b;
  std::vector<std::pair<double, double>> profile = {{r * 0.95, 0.0}, {r, 0.02}, {r, 0.58 * h}};
  for (int i = 1; i <= 6; ++i) {  // shoulder
    const double t = i / 6.0;
    profile.emplace_back(r * (1.0 - 0.62 * (1 - std::cos(t * kPi / 2))), (0.58 + 0.22 * std::sin(t * kPi / 2)) * h);
  }
  profile.emplace_back(r * 0.38, 0.86 * h);  // neck
  profile.emplace_back(r * 0.42, 0.87 * h);  // cap
  profile.emplace_back(r * 0.42, h);
  // Side texture: label on the body, plain colour with highlights above, a coloured cap.
  const cv::Size size = PixelSize(2 * kPi * r, h);
  cv::Mat side(size, CV_8UC3, Mix(s.base, cv::Scalar(255, 255, 255), 0.5));
  const int label_top = static_cast<int>(size.height * (1 - 0.55)),
            label_bottom = static_cast<int>(size.height * (1 - 0.10));
  DrawLabel({size.width, label_bottom - label_top}, s, seed).copyTo(side.rowRange(label_top, label_bottom));
  side.rowRange(0, static_cast<int>(size.height * 0.13)).setTo(s.accent1);
  const cv::Mat cap = DrawLid(PixelSize(2 * r, 2 * r).width, s.accent1, seed + 1);
  const cv::Mat bottom = DrawLid(PixelSize(2 * r, 2 * r).width, Mix(s.base, cv::Scalar(255, 255, 255), 0.5), seed + 2);
  return MakeLathe(profile, side, cap, bottom);
}

}  // namespace

const std::vector<std::string>& BuiltinObjectNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& s : Specs()) out.push_back(s.name);
    return out;
  }();
  return names;
}

TexturedMesh MakeBuiltinObject(const std::string& name) {
  const auto& specs = Specs();
  auto it = std::find_if(specs.begin(), specs.end(), [&](const Spec& s) { return s.name == name; });
  if (it == specs.end()) {
    std::string known;
    for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
    throw MeshError("unknown built-in object '" + name + "' (known: " + known + ")");
  }
  const unsigned seed = static_cast<unsigned>(Fnv1a(name) & 0x7fffffffu);
  TexturedMesh mesh = it->shape == Shape::kBox   ? MakeBox(*it, seed)
                      : it->shape == Shape::kCan ? MakeCan(*it, seed)
                                                 : MakeBottle(*it, seed);
  mesh.source = "builtin:" + name;
  mesh.Validate();
  return mesh;
}

cv::Mat MakeWoodTexture(int size, unsigned seed) {
  cv::RNG rng(seed);
  // Grain runs along x: noise stretched 32x along the boards, then smoothed.
  cv::Mat noise(size / 4, size / 32, CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0, 1);
  cv::Mat grain;
  cv::resize(noise, grain, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(grain, grain, cv::Size(0, 0), 6.0, 1.5);
  cv::Mat fine(size, size, CV_32F);
  rng.fill(fine, cv::RNG::NORMAL, 0, 1);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 0.8);
  cv::Mat out(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      // Grain, knots of darker rings and board seams: enough structure for interest points, as a
      // real table top has.
      const double rings = std::sin(0.06 * y + 1.5 * grain.at<float>(y, x));
      const double board = (y / (size / 4)) % 2 ? 0.05 : -0.03;  // four boards per tile
      const double seam = (y % (size / 4)) < 3 ? -0.35 : 0.0;
      const double v = 0.78 + 0.12 * rings + board + seam + 0.04 * fine.at<float>(y, x);
      const double b = std::clamp(60.0 * v, 0.0, 255.0), g = std::clamp(115.0 * v, 0.0, 255.0),
                   r = std::clamp(165.0 * v, 0.0, 255.0);
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r));
    }
  }
  for (int k = 0; k < 14; ++k) {  // knots
    const cv::Point c = RandomPoint(rng, 0, size, 0, size);
    const int r = rng.uniform(size / 120, size / 40);
    for (int ring = 0; ring < 4; ++ring) {
      cv::ellipse(out, c, cv::Size(r * (ring + 1) * 2, r * (ring + 1)), 0, 0, 360, cv::Scalar(25, 55, 85),
                  std::max(1, r / 3), cv::LINE_AA);
    }
  }
  return out;
}

cv::Mat MakeBackdropTexture(cv::Size size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat wall(size, CV_8UC3, cv::Scalar(200, 208, 214));
  cv::Mat plaster(size.height / 8 + 1, size.width / 8 + 1, CV_8UC3);
  rng.fill(plaster, cv::RNG::NORMAL, 0, 6);
  cv::resize(plaster, plaster, size, 0, 0, cv::INTER_LINEAR);
  wall += plaster;
  static const char* kTitles[] = {"EXHIBIT", "OPEN DAY", "ROBOTS", "LAB 4", "SAFETY FIRST", "SEMINAR"};
  const int posters = 4;
  for (int i = 0; i < posters; ++i) {
    const int pw = size.width / 7 + rng.uniform(0, size.width / 14);
    const int ph = static_cast<int>(pw * 1.4);
    const int x = (i * size.width) / posters + rng.uniform(0, std::max(1, size.width / posters - pw));
    const int y = rng.uniform(size.height / 10, std::max(size.height / 10 + 1, size.height / 2 - ph / 2));
    const cv::Rect r = cv::Rect(x, y, pw, ph) & cv::Rect(0, 0, size.width, size.height);
    if (r.width < 8 || r.height < 8) continue;
    Spec spec{"poster",
              Shape::kBox,
              0,
              0,
              0,
              RandomColour(rng, 60, 250),
              RandomColour(rng, 0, 200),
              RandomColour(rng, 100, 255),
              cv::Scalar(20, 20, 20),
              kTitles[i % 6],
              "room 1.0" + std::to_string(i)};
    DrawLabel(r.size(), spec, seed * 31u + static_cast<unsigned>(i)).copyTo(wall(r));
  }
  return wall;
}

}  // namespace saccade::sim
