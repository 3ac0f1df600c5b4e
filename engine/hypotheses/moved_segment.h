#pragma once
// The part of a plain object's segment that moved when the teacher moved the object: the static
// feature filter's idea carried to pixels. The head stood still during the move, so a pixel of the
// segment (the region above the table where the head looked, engine/hypotheses/parallax.h) whose
// image changed showed what the teacher moved; one that did not change showed something that
// stayed (a neighbouring object that the segment joined), or the moved object where it still
// stands after a move shorter than its own size. The changed pixels are the object for sure; the
// rest of the segment joins them where its colours are the changed pixels' rather than those of
// the segment's unchanged remainder and its surroundings (GrabCut, seeded by the change).

#include <opencv2/core.hpp>
#include <string>

#include "engine/hypotheses/change.h"
#include "engine/util/option_fields.h"

namespace saccade {

struct MovedSegmentOptions {
  ChangeOptions change = ByColour();  ///< what a changed pixel is (threshold, opening; by colour)
  double min_moved = 0.15;            ///< of the segment: at least this share changed, else it did not move
  int min_area = 400;                 ///< pixels: a smaller moved part is no view of the object
  bool complete = true;               ///< the unchanged rest joins where its colours are the moved part's
  int iterations = 3;                 ///< GrabCut's
  int margin = 16;                    ///< pixels around the segment's box that GrabCut sees as surroundings
  int max_pixels = 10000;             ///< a larger box is shrunk to about this many pixels for GrabCut
  int sure_core = 9;                  ///< pixels: the changed part eroded by this is the object for sure
  void Check() const;
  /// The change options of a segment: BGR pixels compared by colour.
  static ChangeOptions ByColour() {
    ChangeOptions o;
    o.colour = true;
    return o;
  }
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Group("change", o.change);
    v.Field("min_moved", o.min_moved, Range{0, 1}, "share of the segment that changed with the move");
    v.Field("min_area", o.min_area, Range::AtLeast(1), "pixels of the smallest moved part");
    v.Field("complete", o.complete, "the unchanged rest of the segment joins by its colours");
    v.Field("iterations", o.iterations, Range{1, 20}, "GrabCut iterations");
    v.Field("margin", o.margin, Range{0, 200}, "pixels of surroundings around the segment");
    v.Field("sure_core", o.sure_core, Range{1, 99}, "pixels of erosion of the changed part's sure core");
    v.Field("max_pixels", o.max_pixels, Range::AtLeast(100), "pixels of GrabCut's box, at most (it is shrunk)");
  }
};

struct MovedSegment {
  bool found = false;
  std::string reason;  ///< when not found: why
  cv::Mat mask;        ///< CV_8U, the image's size, 255 on the part that moved
  int area = 0;        ///< pixels of `mask`
  double moved = 0;    ///< share of the segment's pixels that changed
};

/// The part of `segment` (CV_8U mask of `before`'s size) that moved between `before` and `after`,
/// the same camera's images (BGR) in the same posture before and after the teacher's move.
/// Throws std::invalid_argument for empty images or masks, or ones of different sizes.
MovedSegment MovedPartOfSegment(const cv::Mat& segment, const cv::Mat& before, const cv::Mat& after,
                                const MovedSegmentOptions& options);

}  // namespace saccade
