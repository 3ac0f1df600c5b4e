#pragma once
// What changed between two views of the same camera in the same posture: how the robot finds an
// object the teacher moved when it had no hypothesis of its own (plain, small or half hidden
// objects give the sparse peripheral point cloud too few points; their motion still shows).
//
// The changed pixels are those whose grey level differs by more than a threshold; an opening
// removes isolated pixels; the largest connected region is what the teacher moved (it covers the
// object's place before and after the move). Where it stands: the region's lowest image point is
// taken to touch the table (the ray through it meets the table plane there), and the ray through
// the region's centroid meets the vertical plane through that foot point, facing the camera.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/geometry/stereo.h"
#include "engine/hypotheses/parallax.h"
#include "engine/hypotheses/surfaces.h"
#include "engine/util/option_fields.h"

namespace saccade {

struct ChangeOptions {
  int threshold = 12;  ///< grey levels: a pixel changed when it differs by more
  int opening = 3;     ///< pixels: the structuring element of the opening (1: none)
  int min_area = 40;   ///< pixels: a smaller region is no change
  /// BGR images are compared by the largest of their channels' differences, not by grey level: a
  /// plain green object on a brown table may have the table's grey level.
  bool colour = false;
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("threshold", o.threshold, Range{1, 254}, "grey levels of a changed pixel");
    v.Field("opening", o.opening, Range::AtLeast(1), "pixels of the morphological opening");
    v.Field("min_area", o.min_area, Range::AtLeast(1), "pixels of the smallest changed region");
    v.Field("colour", o.colour, "compare BGR images by the largest channel difference (false: grey levels)");
  }
};

struct ChangedRegion {
  bool found = false;
  cv::Mat mask;  ///< CV_8U, 255 inside the region (the image's size)
  cv::Rect box;
  int area = 0;            ///< pixels
  int changed_pixels = 0;  ///< of the whole image, after the opening
  cv::Point2f centroid;    ///< of the region
  cv::Point2f foot;        ///< the region's lowest point (mean column of its lowest row)
};

/// The pixels that changed between `before` and `after` (BGR or grey, same size and type): CV_8U,
/// 255 where the grey levels (or, with `colour`, any channel) differ by more than the threshold,
/// after the opening. Throws
/// std::invalid_argument for empty images or different sizes or types.
cv::Mat ChangedPixels(const cv::Mat& before, const cv::Mat& after, const ChangeOptions& options);

/// The changed regions between `before` and `after` (BGR or grey, same size and type), each of
/// at least `min_area` pixels, largest first; when there is none, one region with `found` false
/// (and the changed pixels counted). An object moved further than its own size leaves two: the
/// place it left and the one it went to. Throws std::invalid_argument for empty images or
/// different sizes or types.
std::vector<ChangedRegion> ChangedRegions(const cv::Mat& before, const cv::Mat& after, const ChangeOptions& options);

/// The same, of the changed pixels (ChangedPixels) already found. Throws std::invalid_argument
/// unless `changed` is CV_8U.
std::vector<ChangedRegion> RegionsOfChange(const cv::Mat& changed, const ChangeOptions& options);

/// The largest of them (ChangedRegions(...).front()).
ChangedRegion LargestChange(const cv::Mat& before, const cv::Mat& after, const ChangeOptions& options);

/// Where something now stands that was not there before: the `changed` pixels (ChangedPixels)
/// that showed the table before the move and do not show it after (`table_before`,
/// `table_after`: the table masks of AgainstTable for the two views). A move changes the place the
/// object left as well as the one it went to, in one region when they touch and in two when they
/// do not, and the larger may be either; the place it left shows the table after the move, or
/// whatever the object hid (which was not the table before). The largest connected part of at
/// least `min_area` pixels, after the opening; not found when there is none (an untextured table,
/// or a move within the object's own outline). Throws std::invalid_argument unless the three
/// masks are CV_8U of one size.
ChangedRegion ArrivedPart(const cv::Mat& changed, const cv::Mat& table_before, const cv::Mat& table_after,
                          const ChangeOptions& options);

/// The mask of `part` (a part of the changed pixels, as ArrivedPart's) with every one of `regions`
/// (RegionsOfChange of the same pixels) it overlaps: where a moved object overlaps its old place
/// the image changed there too, but that pixel was not the table before, so the arrived part
/// alone misses it; the place it left, when that is a region of its own, is not in it. Throws
/// std::invalid_argument unless `part` is found and every found region's mask has its size.
cv::Mat ChangeAround(const ChangedRegion& part, const std::vector<ChangedRegion>& regions);

/// The left and right images of one stereo pair.
struct ImagePair {
  const cv::Mat& left;
  const cv::Mat& right;
};

/// ArrivedPart between two views of a stereo pair in one posture (`before`, `after`; 8-bit BGR or
/// grey of the cameras' sizes) whose left images' changed pixels are `changed` (ChangedPixels):
/// both pairs against `table` (AgainstTable, the two on two threads). Throws
/// std::invalid_argument as those do.
ChangedRegion ArrivedInPair(const ImagePair& before, const ImagePair& after, const cv::Mat& changed,
                            const StereoGeometry& geometry, const PlaneModel& table, const ParallaxOptions& parallax,
                            const ChangeOptions& options);

/// Where the region stands (world frame), seen by the left camera of `geometry`, on the table
/// plane `table` (its normal is the world's vertical): nothing when the foot ray misses the table
/// (parallel to it, or meeting it behind the camera).
std::optional<Eigen::Vector3d> RegionOnTable(const ChangedRegion& region, const StereoGeometry& geometry,
                                             const PlaneModel& table);

}  // namespace saccade
