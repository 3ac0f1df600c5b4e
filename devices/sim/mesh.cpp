#include "devices/sim/mesh.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string_view>
#include <unordered_map>

namespace saccade::sim {
namespace fs = std::filesystem;

Eigen::AlignedBox3f TexturedMesh::Bounds() const {
  Eigen::AlignedBox3f box;
  for (const auto& p : positions) box.extend(p);
  return box;
}

double TexturedMesh::SurfaceArea() const {
  double area = 0;
  for (const auto& t : triangles) {
    area += 0.5 * (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]).norm();
  }
  return area;
}

double TexturedMesh::UvArea() const {
  if (uvs.empty()) return 0.0;
  double area = 0;
  for (const auto& t : triangles) {
    const Eigen::Vector2f a = uvs[t[1]] - uvs[t[0]], b = uvs[t[2]] - uvs[t[0]];
    area += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x());
  }
  return area;
}

void TexturedMesh::CentreOnBase() {
  const Eigen::AlignedBox3f box = Bounds();
  const Eigen::Vector3f shift(0.5f * (box.min().x() + box.max().x()), 0.5f * (box.min().y() + box.max().y()),
                              box.min().z());
  for (auto& p : positions) p -= shift;
}

void TexturedMesh::ComputeNormals() {
  normals.assign(positions.size(), Eigen::Vector3f::Zero());
  for (const auto& t : triangles) {
    const Eigen::Vector3f n = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    for (uint32_t i : t) normals[i] += n;
  }
  for (auto& n : normals) {
    const float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
  }
}

void TexturedMesh::Validate() const {
  if (positions.empty() || triangles.empty()) throw MeshError(source + ": mesh has no triangles");
  if (normals.size() != positions.size() || uvs.size() != positions.size()) {
    throw MeshError(source + ": mesh attributes are inconsistent");
  }
  for (const auto& t : triangles) {
    for (uint32_t i : t) {
      if (i >= positions.size()) throw MeshError(source + ": triangle index out of range");
    }
  }
  for (const auto& p : positions) {
    if (!p.allFinite()) throw MeshError(source + ": vertex position is not finite");
  }
  if (texture.empty() || texture.type() != CV_8UC3) throw MeshError(source + ": mesh has no texture");
}

namespace {

struct Cursor {
  std::string_view s;
  bool Done() {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    return s.empty();
  }
  bool Float(float& out, bool allow_non_finite = false) {
    if (Done()) return false;
    const char* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    if (ec != std::errc()) return false;
    s.remove_prefix(static_cast<size_t>(ptr - s.data()));
    return allow_non_finite || std::isfinite(out);
  }
  bool Int(long& out) {
    const char* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    if (ec != std::errc()) return false;
    s.remove_prefix(static_cast<size_t>(ptr - s.data()));
    return true;
  }
  std::string_view Word() {
    Done();
    size_t n = 0;
    while (n < s.size() && s[n] != ' ' && s[n] != '\t') ++n;
    std::string_view w = s.substr(0, n);
    s.remove_prefix(n);
    return w;
  }
  std::string_view Rest() {
    Done();
    std::string_view r = s;
    while (!r.empty() && std::isspace(static_cast<unsigned char>(r.back()))) r.remove_suffix(1);
    return r;
  }
};

[[noreturn]] void FailAt(const std::string& file, size_t line, const std::string& what) {
  std::ostringstream out;
  out << file << ":" << line << ": " << what;
  throw MeshError(out.str());
}

std::string ReadAll(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MeshError(path + ": cannot open " + what);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A file that the OBJ or MTL names (its material library, its texture) must be a relative path,
/// as the YCB and other scanned-object folders give them, so that a mesh folder can be moved;
/// and a name with control characters (a NUL would cut the name short) is no file name.
void CheckReferencedName(std::string_view name, const std::string& file, size_t line, const char* what) {
  if (name.empty()) FailAt(file, line, std::string(what) + " without a file name");
  for (const char ch : name) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
      FailAt(file, line, std::string(what) + " name has a control character");
  }
  if (fs::path(name).has_root_path())
    FailAt(file, line, std::string(what) + " '" + std::string(name) + "' is not a path relative to the file");
}

template <typename Fn>
void ForEachLine(const std::string& text, Fn&& fn) {
  size_t line = 0, pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view l(text.data() + pos, end - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    ++line;
    fn(l, line);
    pos = end + 1;
  }
}

/// Finds the diffuse texture (map_Kd) of the first material in an MTL file.
std::string TextureFromMtl(const std::string& mtl_path) {
  const std::string text = ReadAll(mtl_path, "material library");
  std::string texture;
  ForEachLine(text, [&](std::string_view l, size_t line) {
    Cursor c{l};
    if (texture.empty() && c.Word() == "map_Kd") {
      // Options such as -s or -o may precede the file name; the name is the last word. The YCB
      // files end this line with a space, which must not become part of the name.
      std::string_view rest = c.Rest();
      const size_t space = rest.find_last_of(" \t");
      texture = std::string(space == std::string_view::npos ? rest : rest.substr(space + 1));
      CheckReferencedName(texture, mtl_path, line, "diffuse texture (map_Kd)");
    }
  });
  if (texture.empty()) throw MeshError(mtl_path + ": no diffuse texture (map_Kd) in the material library");
  return (fs::path(mtl_path).parent_path() / texture).string();
}

cv::Mat LoadTexture(const std::string& path, double needed_texels_per_metre, double surface_area, double uv_area,
                    int max_size, const std::string& mtl) {
  if (!fs::exists(path)) throw MeshError(mtl + ": texture '" + path + "' does not exist");
  if (!fs::is_regular_file(path)) throw MeshError(mtl + ": texture '" + path + "' is not a file");
  // Decode at reduced size where the cameras cannot resolve the full texture: JPEG decoders
  // scale by 1/2, 1/4, 1/8 during decoding, which is several times faster than full decoding.
  int reduction = 1;
  if (needed_texels_per_metre > 0 && surface_area > 0 && uv_area > 0) {
    // texels per metre of surface = size * sqrt(uv_area / surface_area)
    const double needed_size = needed_texels_per_metre * std::sqrt(surface_area / uv_area);
    cv::Mat header = cv::imread(path, cv::IMREAD_REDUCED_COLOR_8);  // cheap: 1/64 of the pixels
    if (header.empty()) throw MeshError(mtl + ": texture '" + path + "' cannot be decoded as an image");
    const double full = 8.0 * std::max(header.cols, header.rows);
    while (reduction < 8 && full / (2 * reduction) >= needed_size) reduction *= 2;
  }
  const int flag = reduction == 1   ? cv::IMREAD_COLOR
                   : reduction == 2 ? cv::IMREAD_REDUCED_COLOR_2
                   : reduction == 4 ? cv::IMREAD_REDUCED_COLOR_4
                                    : cv::IMREAD_REDUCED_COLOR_8;
  cv::Mat image = cv::imread(path, flag);
  if (image.empty()) throw MeshError(mtl + ": texture '" + path + "' cannot be decoded as an image");
  if (max_size > 0 && std::max(image.cols, image.rows) > max_size) {
    const double s = static_cast<double>(max_size) / std::max(image.cols, image.rows);
    cv::resize(image, image, cv::Size(), s, s, cv::INTER_AREA);
  }
  return image;
}

struct Key {
  long v, t, n;
  bool operator==(const Key& o) const { return v == o.v && t == o.t && n == o.n; }
};
struct KeyHash {
  size_t operator()(const Key& k) const {
    return static_cast<size_t>(k.v) * 73856093u ^ static_cast<size_t>(k.t) * 19349663u ^
           static_cast<size_t>(k.n) * 83492791u;
  }
};

}  // namespace

TexturedMesh LoadObj(const std::string& obj_path, const MeshLoadOptions& options) {
  if (!fs::exists(obj_path)) throw MeshError(obj_path + ": mesh file does not exist");
  const std::string text = ReadAll(obj_path, "mesh file");
  std::vector<Eigen::Vector3f> v, vn;
  std::vector<Eigen::Vector2f> vt;
  std::string mtllib;
  TexturedMesh mesh;
  mesh.source = obj_path;
  std::unordered_map<Key, uint32_t, KeyHash> index;
  bool missing_normals = false;

  auto resolve = [](long i, size_t count) -> long {
    if (i > 0) return i - 1;
    if (i < 0) return static_cast<long>(count) + i;
    return -1;
  };

  ForEachLine(text, [&](std::string_view l, size_t line) {
    Cursor c{l};
    const std::string_view tag = c.Word();
    if (tag == "v") {
      Eigen::Vector3f p;
      if (!c.Float(p.x()) || !c.Float(p.y()) || !c.Float(p.z())) FailAt(obj_path, line, "bad vertex");
      v.push_back(p);
    } else if (tag == "vt") {
      Eigen::Vector2f t;
      if (!c.Float(t.x()) || !c.Float(t.y())) FailAt(obj_path, line, "bad texture coordinate");
      vt.push_back(t);
    } else if (tag == "vn") {
      // Real scans carry the odd "vn nan nan nan" of a degenerate face: such a normal is recomputed
      // from the faces around its vertex.
      Eigen::Vector3f n;
      if (!c.Float(n.x(), true) || !c.Float(n.y(), true) || !c.Float(n.z(), true)) FailAt(obj_path, line, "bad normal");
      if (!n.allFinite() || n.norm() < 1e-12f) {
        n.setZero();
        missing_normals = true;
      }
      vn.push_back(n);
    } else if (tag == "f") {
      std::vector<uint32_t> face;
      while (!c.Done()) {
        std::string_view w = c.Word();
        Key key{-1, -1, -1};
        Cursor wc{w};
        long value = 0;
        if (!wc.Int(value)) FailAt(obj_path, line, "bad face vertex '" + std::string(w) + "'");
        key.v = resolve(value, v.size());
        if (!wc.s.empty() && wc.s.front() == '/') {
          wc.s.remove_prefix(1);
          if (!wc.s.empty() && wc.s.front() != '/') {
            if (!wc.Int(value)) FailAt(obj_path, line, "bad texture index in '" + std::string(w) + "'");
            key.t = resolve(value, vt.size());
          }
          if (!wc.s.empty() && wc.s.front() == '/') {
            wc.s.remove_prefix(1);
            if (!wc.Int(value)) FailAt(obj_path, line, "bad normal index in '" + std::string(w) + "'");
            key.n = resolve(value, vn.size());
          }
        }
        if (!wc.s.empty()) FailAt(obj_path, line, "bad face vertex '" + std::string(w) + "'");
        if (key.v < 0 || key.v >= static_cast<long>(v.size())) FailAt(obj_path, line, "vertex index out of range");
        if (key.t >= static_cast<long>(vt.size()) || key.t < -1) FailAt(obj_path, line, "texture index out of range");
        if (key.n >= static_cast<long>(vn.size()) || key.n < -1) FailAt(obj_path, line, "normal index out of range");
        auto [it, inserted] = index.try_emplace(key, static_cast<uint32_t>(mesh.positions.size()));
        if (inserted) {
          mesh.positions.push_back(v[static_cast<size_t>(key.v)]);
          mesh.uvs.push_back(key.t >= 0 ? vt[static_cast<size_t>(key.t)] : Eigen::Vector2f::Zero());
          if (key.n >= 0) {
            const Eigen::Vector3f& n = vn[static_cast<size_t>(key.n)];
            mesh.normals.push_back(n.isZero() ? Eigen::Vector3f::Zero() : Eigen::Vector3f(n.normalized()));
          } else {
            missing_normals = true;
            mesh.normals.push_back(Eigen::Vector3f::Zero());
          }
        }
        face.push_back(it->second);
      }
      if (face.size() < 3) FailAt(obj_path, line, "face with fewer than 3 vertices");
      for (size_t i = 1; i + 1 < face.size(); ++i) mesh.triangles.push_back({face[0], face[i], face[i + 1]});
    } else if (tag == "mtllib") {
      if (mtllib.empty()) {
        mtllib = std::string(c.Rest());
        CheckReferencedName(mtllib, obj_path, line, "material library (mtllib)");
      }
    }
  });
  if (mesh.triangles.empty()) throw MeshError(obj_path + ": mesh has no faces");
  if (missing_normals) {
    // Fill in only the normals the file did not give (or gave as NaN).
    const std::vector<Eigen::Vector3f> given = mesh.normals;
    mesh.ComputeNormals();
    for (size_t i = 0; i < given.size(); ++i) {
      if (!given[i].isZero()) mesh.normals[i] = given[i];
    }
  }
  if (mtllib.empty()) throw MeshError(obj_path + ": no material library (mtllib); the texture cannot be found");
  const std::string mtl_path = (fs::path(obj_path).parent_path() / mtllib).string();
  if (!fs::exists(mtl_path)) throw MeshError(obj_path + ": material library '" + mtl_path + "' does not exist");
  const std::string texture_path = TextureFromMtl(mtl_path);
  mesh.texture = LoadTexture(texture_path, options.texels_per_metre, mesh.SurfaceArea(), mesh.UvArea(),
                             options.max_texture_size, mtl_path);
  mesh.Validate();
  return mesh;
}

TexturedMesh LoadObjectFolder(const std::string& folder, const MeshLoadOptions& options) {
  if (!fs::is_directory(folder)) throw MeshError(folder + ": mesh folder does not exist");
  const fs::path obj = fs::path(folder) / "textured.obj";
  if (!fs::exists(obj)) throw MeshError(folder + ": mesh folder has no textured.obj");
  return LoadObj(obj.string(), options);
}

void WriteObjectFolder(const TexturedMesh& mesh, const std::string& folder, const std::string& texture_name) {
  mesh.Validate();
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw MeshError(folder + ": cannot create the mesh folder: " + error.message());
  const fs::path dir(folder);
  const auto write_text = [](const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out.flush()) throw MeshError(path.string() + ": cannot be written");
  };
  std::ostringstream obj;
  obj.precision(9);  // float positions survive the text round trip
  obj << "mtllib textured.mtl\nusemtl material_0\n";
  for (const auto& p : mesh.positions) obj << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : mesh.uvs) obj << "vt " << t.x() << ' ' << t.y() << '\n';
  for (const auto& n : mesh.normals) obj << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
  for (const auto& t : mesh.triangles) {
    obj << 'f';
    for (uint32_t i : t) obj << ' ' << i + 1 << '/' << i + 1 << '/' << i + 1;
    obj << '\n';
  }
  write_text(dir / "textured.obj", obj.str());
  write_text(dir / "textured.mtl", "newmtl material_0\nKd 1 1 1\nmap_Kd " + texture_name + "\n");
  const fs::path texture = dir / texture_name;
  bool written = false;
  try {
    written = cv::imwrite(texture.string(), mesh.texture);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) throw MeshError(texture.string() + ": the texture cannot be written");
}

}  // namespace saccade::sim
