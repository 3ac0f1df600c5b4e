#pragma once
// A table that a person arranges by hand: the objects a top-down view shows, and the moves a
// hand makes there (drag an object, turn it, put one on the table, take one away). The simulated
// head offers one (devices/sim/sim_devices.h); a real head's table is arranged by the person's
// own hands, so it has none. Used on the controller's worker thread, as the rest of a DeviceSet.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/geometry/camera.h"
#include "engine/geometry/rigid.h"

namespace saccade {

/// An object on the table, in the world frame (x forward from the head, y left, z up).
struct TableObject {
  std::string name;
  std::string mesh;                        ///< its mesh reference, as a scene file writes it
  double x = 0, y = 0, yaw = 0;            ///< its base centre on the table, its turn about the vertical
  std::vector<Eigen::Vector2d> footprint;  ///< its outline on the table (convex, counter-clockwise)
};

/// A camera's view of the table: the outline of what it sees of the table plane (the image's
/// border cast onto z = 0, cut `reach` metres from the camera where the border's rays run above
/// the horizon).
struct TableCameraView {
  std::vector<Eigen::Vector2d> outline;
  bool foveal = false;
};

/// What the camera at `world_from_camera` sees of the table plane z = 0: the border of its image
/// sampled every few pixels, each ray cut where it meets the plane or `reach` metres out (a ray
/// that runs above the horizon, or meets the plane farther).
TableCameraView CameraOnTable(const Isometry3d& world_from_camera, const CameraIntrinsics& intrinsics, bool foveal,
                              double reach = 2.0);

/// What a top-down view of the table shows.
struct TableLayout {
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  ///< the table top
  std::vector<TableObject> objects;
  /// Mesh references that can be put on the table ("builtin:NAME", "data:ycb/NAME").
  std::vector<std::string> addable;

  /// Index of the object named `name`, or -1.
  int Find(const std::string& name) const;
};

/// What a hand move did.
struct HandMove {
  std::string object;
  double x = 0, y = 0, yaw = 0;  ///< where the object stands after the move
  /// Why it stopped short of where the hand took it: the name of the object it touched, "the
  /// table's edge", or "" when it got there.
  std::string stopped_by;
  bool let_go = false;  ///< the hand let go of it (the move is over; the warnings are in)
  /// After the hand let go: what the simulated teacher would not have done (too far, turned too
  /// much, out of every camera's view); the session may still follow it, or say why it could not.
  std::vector<std::string> warnings;
  /// After the hand let go: what the left peripheral camera sees now (BGR; empty before).
  cv::Mat left_view;
};

class Arrangement {
 public:
  virtual ~Arrangement() = default;
  virtual TableLayout Layout() const = 0;
  /// Moves `object` towards (x, y, yaw) the way a hand slides it on the table: along the
  /// straight path from where it stands, as far as it goes without entering another object or
  /// leaving the table top. The cameras see it there at their next frame. Throws
  /// std::invalid_argument for an unknown object.
  virtual HandMove Slide(const std::string& object, double x, double y, double yaw) = 0;
  /// The hand let go of `object`: its pose, the warnings for the move since the cameras last saw
  /// it, and what the left peripheral camera sees now.
  virtual HandMove LetGo(const std::string& object) = 0;
  /// Puts an object of mesh `mesh` (one of Layout().addable, or any scene file's mesh reference)
  /// on a free place of the table, as near the middle of the cameras' view as there is room;
  /// returns its name. Throws std::runtime_error naming the mesh when it cannot be loaded or
  /// there is no room.
  virtual std::string Add(const std::string& mesh) = 0;
  /// Takes `object` away. Throws std::invalid_argument for an unknown object.
  virtual void Remove(const std::string& object) = 0;
};

}  // namespace saccade
