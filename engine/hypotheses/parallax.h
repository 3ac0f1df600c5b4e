#pragma once
// The object where the head looks, segmented in the left foveal image by plane plus parallax: the
// right image is warped onto the left through the table plane (each left pixel's ray meets the
// table; that table point is looked up in the right image), so every pixel that shows the table
// matches its warped counterpart and every pixel that shows something above the table does not
// (its parallax relative to the plane grows with its height). This needs no texture on the object
// and no colour difference from the table: it finds a plain banana, and a wooden block on a wooden
// table, whose stereo points are too few for the feature filters.
//
// A pixel is taken for the table when its patch, brightness offset removed, matches the warped
// right image's and has texture (a uniform patch matches itself anywhere and so says nothing).
// Everything else in view is a candidate; an opening cuts thin bridges; the connected candidate
// region at (or nearest to) the fixation pixel, its holes filled, is the object. A region that
// covers too much of the image is not an object (an untextured table, or the plane is wrong).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "engine/geometry/stereo.h"
#include "engine/hypotheses/surfaces.h"
#include "engine/util/option_fields.h"

namespace saccade {

struct ParallaxOptions {
  int downsample = 2;              ///< works on the images shrunk by this factor (1, 2 or 4)
  int patch = 5;                   ///< pixels (working resolution): the side of the compared patches
  double min_texture = 2.0;        ///< grey levels: mean absolute deviation of a patch with texture
  double height_step = 0.005;      ///< metres between the swept planes parallel to the table
  double max_height = 0.30;        ///< metres: the highest swept plane
  double table_tolerance = 0.005;  ///< metres: planes this near the table count as the table
  double min_height = 0.012;       ///< metres: the lowest plane that counts as above the table
  double margin = 1.5;             ///< a plane above must explain a patch this many times better
  double object_radius = 0.10;     ///< metres: the object lies within this of the fixation's vertical
  double interior_reach = 60;      ///< pixels (full resolution): how far a plain inside reaches from parallax
  double min_above = 0.03;         ///< of the region: at least this share surely off the table
  int opening = 3;                 ///< pixels (working resolution): the opening's structuring element
  double search_radius = 80;       ///< pixels (full resolution): how far from the fixation the object may start
  int min_area = 400;              ///< pixels (full resolution): a smaller region is no object
  double max_fraction = 0.7;       ///< of the image: a larger region is no object
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("downsample", o.downsample, "works on the images shrunk by this factor (1, 2 or 4)");
    v.Field("patch", o.patch, "patch side, pixels (working resolution)");
    v.Field("min_texture", o.min_texture, Range::AtLeast(0), "grey levels of contrast a patch needs");
    v.Field("height_step", o.height_step, Range::Above(0), "metres between the swept planes parallel to the table");
    v.Field("max_height", o.max_height, "metres: the highest swept plane");
    v.Field("table_tolerance", o.table_tolerance, Range::AtLeast(0), "metres around the table of what is the table");
    v.Field("min_height", o.min_height, "metres above the table of what stands on it");
    v.Field("margin", o.margin, Range::AtLeast(1), "a plane above must explain a patch this many times better");
    v.Field("object_radius", o.object_radius, Range::Above(0), "metres around the fixation of the object");
    v.Field("interior_reach", o.interior_reach, Range::Above(0), "pixels (full resolution) inward of the interior");
    v.Field("min_above", o.min_above, Range{0, 1}, "share of the region above the table");
    v.Field("opening", o.opening, Range::AtLeast(1), "pixels (working resolution) of the opening");
    v.Field("search_radius", o.search_radius, Range::AtLeast(0),
            "pixels (full resolution) around the fixation of the segment");
    v.Field("min_area", o.min_area, Range::AtLeast(1), "pixels (full resolution) of the smallest segment");
    v.Field("max_fraction", o.max_fraction, Range{0, 1, true, false}, "largest share of the image of a segment");
  }
};

struct ParallaxSegment {
  bool found = false;
  std::string reason;             ///< when not found: why
  cv::Mat mask;                   ///< CV_8U, the left image's size, 255 on the object
  cv::Rect box;                   ///< of the mask
  int area = 0;                   ///< pixels
  double fraction_off_plane = 0;  ///< of the image's pixels in view of both cameras: not the table
  cv::Mat off_plane;              ///< CV_8U, working resolution: 255 where the table does not explain the pair
};

/// The object at `fixation` (a world point: where the head looks) in a stereo pair whose geometry is `stereo`,
/// standing on `table` (world frame). `left` and `right` are 8-bit BGR or grey images of the
/// cameras' sizes. Throws std::invalid_argument for empty images or ones of another size or type.
ParallaxSegment SegmentAbovePlane(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& stereo,
                                  const PlaneModel& table, const Eigen::Vector3d& fixation,
                                  const ParallaxOptions& options);

/// A stereo pair's pixels against the table plane, over the whole view (CV_8U, the left image's
/// size, 255 inside): `table` where a textured patch is explained by the table as well as by any
/// plane above it, `above` where a plane above explains it clearly better. The rest is neither:
/// untextured (an object's plain inside), as well explained either way, or unseen by the right
/// camera. What SegmentAbovePlane segments near the fixation.
struct TableParallax {
  cv::Mat table, above;
};
/// Throws std::invalid_argument as SegmentAbovePlane does.
TableParallax AgainstTable(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& stereo,
                           const PlaneModel& table, const ParallaxOptions& options);

/// Where the left camera's ray through `pixel` meets the upright plane (parallel to the table's
/// normal `up`) through `through` that faces the camera: the depth a segment, which has none of its
/// own, is given. Nothing when the ray runs along the plane or meets it behind the camera.
std::optional<Eigen::Vector3d> OnUprightPlane(const StereoGeometry& stereo, const Eigen::Vector3d& up,
                                              const Eigen::Vector3d& through, const cv::Point2d& pixel);

/// The centre of a found segment (the mean of its pixels) on the upright plane through
/// `fixation` (OnUprightPlane): where the head looks to bring the segmented object to the
/// foveal centre. Nothing for a segment not found.
std::optional<Eigen::Vector3d> SegmentCentre(const ParallaxSegment& segment, const StereoGeometry& stereo,
                                             const Eigen::Vector3d& up, const Eigen::Vector3d& fixation);

}  // namespace saccade
