#pragma once
// Object appearance and recognition (the paper's section VI).
//
// - Vocabulary: k-means (cv::kmeans, k-means++ seeding) of SIFT descriptors; a descriptor's word
//   is its nearest centre (squared L2).
// - Bag of features (BoF): the histogram of the words of an object's confirmed features.
// - Hue: a saturation-weighted hue histogram (Hanbury's IHLS saturation, max(R,G,B) - min(R,G,B):
//   unlike HSV's, it is near zero for dark pixels, whose hue is noise) over the pixels inside the
//   ellipse spanned by the principal axes of the confirmed features' image positions (semi-axes
//   `ellipse_sigmas` standard deviations). Each pixel's weight is shared linearly between the two
//   nearest bins, so a hue on a bin edge does not flip between bins.
// - Distance: both histograms are L1-normalised; the chi-square distance of two of them is
//   d(a, b) = 1/2 sum_i (a_i - b_i)^2 / (a_i + b_i), which lies in [0, 1] (0: equal, 1: disjoint
//   supports). An object's distance to a stored view is w d_bof + (1 - w) d_hue; when one of the
//   two histograms is missing (no vocabulary yet, no pixels), the other alone.
// - Decision: k nearest stored views vote for their objects (ties go to the smaller summed
//   distance). Beyond the paper, the answer is "unknown" when the nearest view is farther than a
//   threshold that the database learns from itself: leave-one-out, each stored view's distance
//   to the nearest view of the same object that comes from another recording (another session, or
//   another photograph) is a distance that a known object has; the threshold is their
//   `known_quantile` quantile.

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>
#include "engine/util/option_fields.h"

namespace saccade {

struct VocabularyOptions {
  int words = 500;               ///< vocabulary size (k of k-means)
  int iterations = 15;           ///< k-means iterations at most
  double epsilon = 1e-4;         ///< k-means stops when no centre moves more than this (relative)
  int max_descriptors = 100000;  ///< a larger training set is subsampled (evenly, deterministic)
  uint64_t seed = 0x5acade;      ///< of k-means++ seeding
  void Check() const;
};

class Vocabulary {
 public:
  Vocabulary() = default;
  /// Centres, one CV_32F row each (128 columns for SIFT). Throws std::invalid_argument otherwise.
  explicit Vocabulary(cv::Mat centers);
  /// k-means of `descriptors` (CV_32F rows). Throws std::invalid_argument when there are fewer
  /// descriptors than words.
  static Vocabulary Build(const cv::Mat& descriptors, const VocabularyOptions& options);

  int size() const { return centers_.rows; }
  bool empty() const { return centers_.empty(); }
  const cv::Mat& centers() const { return centers_; }
  /// A hash of the centres: two databases whose vocabularies hash alike share histograms.
  uint64_t Fingerprint() const { return fingerprint_; }
  /// Each descriptor's word.
  std::vector<int> Assign(const cv::Mat& descriptors) const;
  /// L1-normalised histogram of the descriptors' words (all zero without descriptors).
  std::vector<float> Histogram(const cv::Mat& descriptors) const;

 private:
  cv::Mat centers_;
  uint64_t fingerprint_ = 0;
};

struct HueOptions {
  int bins = 32;                 ///< over 0-360 degrees
  double ellipse_sigmas = 2.0;   ///< semi-axes of the ellipse, in standard deviations of the points
  double min_saturation = 0.02;  ///< pixels below this chroma (0-1) do not count
  /// Chroma levels per hue bin (1: hue alone). With c levels the histogram has bins x c entries,
  /// hue-major; a pixel's weight is shared linearly between the two nearest of the level centres
  /// (j + 1/2) / c over chroma 0-1, so a pale and a vivid object of one hue differ.
  int chroma_bins = 1;
  /// The histogram's length: bins x chroma_bins.
  size_t Length() const { return static_cast<size_t>(bins) * static_cast<size_t>(chroma_bins); }
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("bins", o.bins, Range{2, 360}, "over 0-360 degrees");
    v.Field("ellipse_sigmas", o.ellipse_sigmas, Range::Above(0),
            "semi-axes of the ellipse, in standard deviations of the points");
    v.Field("min_saturation", o.min_saturation, Range{0, 1, false, true},
            "pixels below this chroma (0-1) do not count");
    v.Field("chroma_bins", o.chroma_bins, Range{1, 16}, "chroma levels per hue bin (1: hue alone)");
  }
};

/// The ellipse of a set of image points: centre, semi-axes (pixels) and the angle of the first.
struct FeatureEllipse {
  cv::Point2d center;
  double a = 0, b = 0, angle = 0;
  bool Contains(double x, double y) const;
};
/// Needs 3 points or more; fewer give an ellipse with zero axes (containing nothing).
FeatureEllipse EllipseOfPoints(const std::vector<cv::Point2f>& points, double sigmas);

/// The saturation-weighted hue histogram of the BGR image inside the ellipse of `points`
/// (L1-normalised; all zero when nothing in it has colour).
std::vector<float> HueHistogram(const cv::Mat& bgr, const std::vector<cv::Point2f>& points, const HueOptions& options);
std::vector<float> HueHistogram(const cv::Mat& bgr, const FeatureEllipse& ellipse, const HueOptions& options);
/// The same inside `mask` (CV_8U, the image's size, non-zero inside: a segmented object).
std::vector<float> HueHistogram(const cv::Mat& bgr, const cv::Mat& mask, const HueOptions& options);

/// The appearance of an object in one view, or accumulated over views.
struct Appearance {
  std::vector<float> bof;  ///< L1-normalised word histogram (empty: no vocabulary)
  std::vector<float> hue;  ///< L1-normalised hue histogram (empty: none)
  int features = 0;        ///< confirmed features it was made of
};

/// 1/2 sum (a - b)^2 / (a + b) of two L1-normalised histograms of one length. An all-zero
/// histogram is at distance 1 from any other (and 0 from another all-zero one).
double ChiSquare(const std::vector<float>& a, const std::vector<float>& b);

struct RecognitionOptions {
  double bof_weight = 0.5;  ///< w; the hue histogram has 1 - w
  int k = 1;                ///< nearest views that vote
  /// A nearest distance above this is "unknown" (a negative value: never unknown).
  double unknown_threshold = -1;
  int best_objects = 5;  ///< objects listed in an answer, nearest first
  /// The quantile of the leave-one-out distances of known objects that becomes the unknown
  /// threshold (RecognitionIndex::LearnUnknownThreshold). On COIL-100 (5 folds, 20 objects held
  /// out) 0.9 kept 98.0 % of the known objects' views and answered "unknown" to 93.8 % of the others.
  double known_quantile = 0.9;
  void Check() const;
};

/// Distance of two appearances under `options` (see the top of this file).
double AppearanceDistance(const Appearance& a, const Appearance& b, const RecognitionOptions& options);

struct ObjectMatch {
  int64_t object = -1;
  double distance = 0;  ///< of its nearest view
  double bof = 0, hue = 0;
  int64_t view = -1;  ///< that view's id
};

struct RecognitionAnswer {
  int64_t object = -1;  ///< the answer; -1 when unknown, the database is empty or the query holds nothing
  bool unknown = false;
  double distance = 0;               ///< to the nearest view
  std::vector<ObjectMatch> nearest;  ///< the nearest objects, nearest first
};

/// Stored views to recognise against: a bag-of-features inverted index (a query's chi-square
/// distance is 1 - sum over the words it shares with a view of 2 a b / (a + b), so only the views
/// that share words are visited) and the hue histograms.
class RecognitionIndex {
 public:
  /// `group`: what recorded the view (a session, a photograph); used by the leave-one-out.
  void Add(int64_t object, int64_t view, int64_t group, const Appearance& appearance);
  size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  RecognitionAnswer Recognise(const Appearance& query, const RecognitionOptions& options) const;

  /// Leave-one-out distances: per stored view, the distance to the nearest view of the same object
  /// from another group (views whose object has a single group are skipped).
  std::vector<double> KnownDistances(const RecognitionOptions& options) const;
  /// The `options.known_quantile` quantile of KnownDistances (negative when there are none).
  double LearnUnknownThreshold(const RecognitionOptions& options) const;

 private:
  using Sparse = std::vector<std::pair<int, float>>;  // (word, value), words ascending
  struct Entry {
    int64_t object, view, group;
    Sparse bof;
    std::vector<float> hue;
  };
  RecognitionAnswer Search(const Sparse& bof, bool has_bof, const std::vector<float>& hue,
                           const RecognitionOptions& options) const;
  std::vector<Entry> entries_;
  std::vector<std::vector<std::pair<int, float>>> postings_;  // per word: (entry, value)
};

/// What recognition needs: the vocabulary and, per representation ("image", "peripheral",
/// "foveal_rbmf", "foveal_sff"), the stored views and the learned unknown threshold
/// (ObjectStore::LoadRecogniser builds one from a database).
struct Recogniser {
  Vocabulary vocabulary;  ///< empty: the hue histogram alone
  RecognitionOptions options;
  std::map<std::string, RecognitionIndex> index;
  std::map<std::string, double> unknown_threshold;
  std::map<int64_t, std::string> names;  ///< object id -> name
  /// The answer for `representation` (an empty answer when nothing of it is stored).
  RecognitionAnswer Recognise(const std::string& representation, const Appearance& query) const;
  std::string Name(int64_t object) const;  ///< "unknown" for -1
  /// The answer's object name; "unknown" when it was rejected, "none" when there was nothing to
  /// recognise (an empty database or a query without features).
  std::string AnswerName(const RecognitionAnswer& answer) const;
};

}  // namespace saccade
