#pragma once
// Textured triangle meshes for the simulator: Wavefront OBJ + MTL + one texture image (the YCB
// layout: textured.obj, textured.mtl, texture_map.*), and the meshes the project generates itself.
//
// Conventions after loading: one vertex per distinct (position, uv, normal) triple of the OBJ,
// texture coordinates with OpenGL's bottom-left origin (as OBJ stores them), the texture image as
// loaded by OpenCV (BGR, top row first).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace saccade::sim {

class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TexturedMesh {
  std::vector<Eigen::Vector3f> positions;  ///< metres, in the object's frame
  std::vector<Eigen::Vector3f> normals;    ///< unit length, one per vertex
  std::vector<Eigen::Vector2f> uvs;        ///< texture coordinates, bottom-left origin
  std::vector<std::array<uint32_t, 3>> triangles;
  cv::Mat texture;     ///< CV_8UC3 BGR
  std::string source;  ///< where it came from, for messages

  Eigen::AlignedBox3f Bounds() const;
  /// Total surface area in square metres.
  double SurfaceArea() const;
  /// Area covered in texture space (fraction of the unit square, overlaps counted twice).
  double UvArea() const;
  /// Moves the mesh so that its frame's origin is the centre of its bounding box in x and y and
  /// its lowest point in z: the object then stands on z = 0 (z is up).
  void CentreOnBase();
  /// Recomputes smooth vertex normals from the triangles (area-weighted).
  void ComputeNormals();
  /// Throws MeshError if indices are out of range, the mesh is empty or values are not finite.
  void Validate() const;
};

struct MeshLoadOptions {
  /// Textures are decoded at the smallest of 1/1, 1/2, 1/4, 1/8 of their size that still gives
  /// at least this many texels per metre of surface (the simulator passes what its foveal camera
  /// resolves at the closest working distance). 0 keeps the full size.
  double texels_per_metre = 0.0;
  /// Never keep a texture larger than this on a side (0 = no limit).
  int max_texture_size = 4096;
};

/// Loads a Wavefront OBJ with its material library and diffuse texture (map_Kd). Handles what
/// real files do: CRLF line ends, trailing white space after the texture name (YCB), polygons
/// (fanned into triangles), negative indices, faces without normals (normals computed).
/// Throws MeshError naming the file, the line and the problem.
TexturedMesh LoadObj(const std::string& obj_path, const MeshLoadOptions& options = {});

/// Loads the object in a YCB-layout folder (folder/textured.obj with its .mtl and texture).
TexturedMesh LoadObjectFolder(const std::string& folder, const MeshLoadOptions& options = {});

/// Writes `mesh` as an object folder in the YCB layout: folder/textured.obj (positions, texture
/// coordinates and normals, one per vertex), folder/textured.mtl and folder/`texture_name` (its
/// format from the extension; PNG keeps the texture exactly). LoadObjectFolder reads it back.
/// Creates the folder; throws MeshError naming the file that could not be written.
void WriteObjectFolder(const TexturedMesh& mesh, const std::string& folder,
                       const std::string& texture_name = "texture_map.png");

}  // namespace saccade::sim
