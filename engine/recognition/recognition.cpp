#include "engine/recognition/recognition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "engine/util/hash.h"

namespace saccade {
namespace {

void Require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

// Chi-square term sum of two dense L1-normalised histograms (without the 1/2).
double DenseChi2(const float* a, const float* b, size_t n) {
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(a[i]) + b[i];
    if (s > 0) {
      const double d = static_cast<double>(a[i]) - b[i];
      sum += d * d / s;
    }
  }
  return sum;
}

bool AllZero(const std::vector<float>& h) {
  return std::all_of(h.begin(), h.end(), [](float v) { return v == 0.0f; });
}

double HueChi2(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.empty() || b.empty()) return -1;  // missing
  if (a.size() != b.size())
    throw std::invalid_argument("hue histograms of different lengths (" + std::to_string(a.size()) + " and " +
                                std::to_string(b.size()) +
                                "): the stored views were described with other hue options (HueOptions::bins, "
                                "chroma_bins)");
  return ChiSquare(a, b);
}

double Combine(double bof, double hue, double w) {
  if (bof < 0 && hue < 0) return 1;
  if (bof < 0) return hue;
  if (hue < 0) return bof;
  return w * bof + (1 - w) * hue;
}

}  // namespace

void VocabularyOptions::Check() const {
  Require(words >= 2, "VocabularyOptions::words must be at least 2");
  Require(iterations >= 1, "VocabularyOptions::iterations must be at least 1");
  Require(epsilon >= 0, "VocabularyOptions::epsilon must not be negative");
  Require(max_descriptors >= words, "VocabularyOptions::max_descriptors must be at least words");
}

Vocabulary::Vocabulary(cv::Mat centers) : centers_(std::move(centers)) {
  if (centers_.empty() || centers_.type() != CV_32F || centers_.dims != 2)
    throw std::invalid_argument("a vocabulary needs CV_32F centres, one per row");
  if (!centers_.isContinuous()) centers_ = centers_.clone();
  fingerprint_ = Fnv1a(std::string_view(reinterpret_cast<const char*>(centers_.data), centers_.total() * 4),
                       Fnv1a(std::to_string(centers_.rows) + "x" + std::to_string(centers_.cols)));
}

Vocabulary Vocabulary::Build(const cv::Mat& descriptors, const VocabularyOptions& options) {
  options.Check();
  if (descriptors.type() != CV_32F) throw std::invalid_argument("vocabulary: descriptors must be CV_32F");
  if (descriptors.rows < options.words)
    throw std::invalid_argument("vocabulary: " + std::to_string(descriptors.rows) + " descriptors for " +
                                std::to_string(options.words) + " words");
  cv::Mat data = descriptors;
  if (descriptors.rows > options.max_descriptors) {
    data.create(options.max_descriptors, descriptors.cols, CV_32F);
    const double step = static_cast<double>(descriptors.rows) / options.max_descriptors;
    for (int i = 0; i < options.max_descriptors; ++i) descriptors.row(static_cast<int>(i * step)).copyTo(data.row(i));
  }
  cv::setRNGSeed(static_cast<int>(options.seed & 0x7fffffff));
  cv::Mat labels, centers;
  cv::kmeans(data, options.words, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.iterations, options.epsilon), 1,
             cv::KMEANS_PP_CENTERS, centers);
  return Vocabulary(centers);
}

std::vector<int> Vocabulary::Assign(const cv::Mat& descriptors) const {
  std::vector<int> words;
  if (descriptors.empty()) return words;
  if (empty()) throw std::logic_error("vocabulary: empty");
  if (descriptors.type() != CV_32F || descriptors.cols != centers_.cols)
    throw std::invalid_argument("vocabulary: descriptors of another type or length than the centres");
  cv::Mat dist, nidx;
  cv::batchDistance(descriptors, centers_, dist, CV_32F, nidx, cv::NORM_L2SQR, 1);
  words.resize(descriptors.rows);
  for (int i = 0; i < descriptors.rows; ++i) words[i] = nidx.at<int>(i, 0);
  return words;
}

std::vector<float> Vocabulary::Histogram(const cv::Mat& descriptors) const {
  std::vector<float> h(size(), 0.0f);
  const auto words = Assign(descriptors);
  for (int w : words) h[w] += 1.0f;
  if (!words.empty())
    for (auto& v : h) v /= static_cast<float>(words.size());
  return h;
}

void HueOptions::Check() const { CheckRanges(*this, "hue: "); }

bool FeatureEllipse::Contains(double x, double y) const {
  if (a <= 0 || b <= 0) return false;
  const double dx = x - center.x, dy = y - center.y;
  const double c = std::cos(angle), s = std::sin(angle);
  const double u = (c * dx + s * dy) / a, v = (-s * dx + c * dy) / b;
  return u * u + v * v <= 1.0;
}

FeatureEllipse EllipseOfPoints(const std::vector<cv::Point2f>& points, double sigmas) {
  FeatureEllipse e;
  if (points.size() < 3) return e;
  double mx = 0, my = 0;
  for (const auto& p : points) mx += p.x, my += p.y;
  mx /= points.size();
  my /= points.size();
  double sxx = 0, syy = 0, sxy = 0;
  for (const auto& p : points) {
    sxx += (p.x - mx) * (p.x - mx);
    syy += (p.y - my) * (p.y - my);
    sxy += (p.x - mx) * (p.y - my);
  }
  sxx /= points.size();
  syy /= points.size();
  sxy /= points.size();
  // Eigen decomposition of the 2x2 covariance.
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double l1 = tr / 2 + disc, l2 = std::max(0.0, tr / 2 - disc);
  e.center = {mx, my};
  e.angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  e.a = sigmas * std::sqrt(l1);
  e.b = sigmas * std::sqrt(l2);
  return e;
}

std::vector<float> HueHistogram(const cv::Mat& bgr, const std::vector<cv::Point2f>& points, const HueOptions& options) {
  return HueHistogram(bgr, EllipseOfPoints(points, options.ellipse_sigmas), options);
}

namespace {
// The saturation-weighted hue histogram of the pixels of `box` that `inside(x, y)` accepts.
template <typename Inside>
std::vector<float> HueInside(const cv::Mat& bgr, cv::Rect box, const HueOptions& options, Inside inside) {
  const int levels = options.chroma_bins;
  const size_t n = options.Length();
  std::vector<double> h(n, 0.0);
  box &= cv::Rect(0, 0, bgr.cols, bgr.rows);
  const double bin_width = 360.0 / options.bins;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!inside(x, y)) continue;
      const int b = row[x][0], g = row[x][1], rr = row[x][2];
      const int mx = std::max({rr, g, b}), mn = std::min({rr, g, b});
      const double chroma = (mx - mn) / 255.0;
      if (chroma <= options.min_saturation) continue;
      double hue;  // degrees
      const double c = mx - mn;
      if (mx == rr)
        hue = 60.0 * std::fmod((g - b) / c + 6.0, 6.0);
      else if (mx == g)
        hue = 60.0 * ((b - rr) / c + 2.0);
      else
        hue = 60.0 * ((rr - g) / c + 4.0);
      // Linear share between the two nearest bin centres (circular).
      const double pos = hue / bin_width - 0.5;
      const double lo = std::floor(pos);
      const double frac = pos - lo;
      const int i0 = (static_cast<int>(lo) + options.bins) % options.bins;
      const int i1 = (i0 + 1) % options.bins;
      // The chroma level: linear share between the two nearest level centres (not circular).
      const double cpos = std::clamp(chroma * levels - 0.5, 0.0, levels - 1.0);
      const int j0 = std::min(static_cast<int>(cpos), levels - 1), j1 = std::min(j0 + 1, levels - 1);
      const double cfrac = cpos - j0;
      const double w0 = chroma * (1 - frac), w1 = chroma * frac;
      h[static_cast<size_t>(i0) * levels + j0] += w0 * (1 - cfrac);
      h[static_cast<size_t>(i0) * levels + j1] += w0 * cfrac;
      h[static_cast<size_t>(i1) * levels + j0] += w1 * (1 - cfrac);
      h[static_cast<size_t>(i1) * levels + j1] += w1 * cfrac;
    }
  }
  const double total = std::accumulate(h.begin(), h.end(), 0.0);
  std::vector<float> out(n, 0.0f);
  if (total > 0)
    for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(h[i] / total);
  return out;
}
}  // namespace

std::vector<float> HueHistogram(const cv::Mat& bgr, const FeatureEllipse& e, const HueOptions& options) {
  options.Check();
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::invalid_argument("hue histogram: image must be 8-bit BGR");
  if (!(e.a > 0 && e.b > 0)) return std::vector<float>(options.Length(), 0.0f);
  const double r = std::max(e.a, e.b);
  const int x0 = static_cast<int>(std::floor(e.center.x - r)), x1 = static_cast<int>(std::ceil(e.center.x + r));
  const int y0 = static_cast<int>(std::floor(e.center.y - r)), y1 = static_cast<int>(std::ceil(e.center.y + r));
  return HueInside(bgr, cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1), options,
                   [&](int x, int y) { return e.Contains(x, y); });
}

std::vector<float> HueHistogram(const cv::Mat& bgr, const cv::Mat& mask, const HueOptions& options) {
  options.Check();
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::invalid_argument("hue histogram: image must be 8-bit BGR");
  if (mask.size() != bgr.size() || mask.type() != CV_8U)
    throw std::invalid_argument("hue histogram: the mask must be 8-bit and of the image's size");
  return HueInside(bgr, cv::boundingRect(mask), options, [&](int x, int y) { return mask.at<uint8_t>(y, x) != 0; });
}

double ChiSquare(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("chi-square of histograms of different lengths");
  const bool za = AllZero(a), zb = AllZero(b);
  if (za && zb) return 0;
  if (za || zb) return 1;
  return std::min(1.0, 0.5 * DenseChi2(a.data(), b.data(), a.size()));
}

void RecognitionOptions::Check() const {
  Require(bof_weight >= 0 && bof_weight <= 1, "RecognitionOptions::bof_weight must be in [0, 1]");
  Require(k >= 1, "RecognitionOptions::k must be at least 1");
  Require(best_objects >= 1, "RecognitionOptions::best_objects must be at least 1");
  Require(known_quantile > 0 && known_quantile <= 1, "RecognitionOptions::known_quantile must be in (0, 1]");
}

double AppearanceDistance(const Appearance& a, const Appearance& b, const RecognitionOptions& options) {
  const double bof = (a.bof.empty() || b.bof.empty()) ? -1 : ChiSquare(a.bof, b.bof);
  return Combine(bof, HueChi2(a.hue, b.hue), options.bof_weight);
}

void RecognitionIndex::Add(int64_t object, int64_t view, int64_t group, const Appearance& appearance) {
  Entry e{object, view, group, {}, appearance.hue};
  for (size_t w = 0; w < appearance.bof.size(); ++w)
    if (appearance.bof[w] > 0) e.bof.emplace_back(static_cast<int>(w), appearance.bof[w]);
  if (!appearance.bof.empty()) {
    if (postings_.empty()) postings_.resize(appearance.bof.size());
    if (postings_.size() != appearance.bof.size())
      throw std::invalid_argument("recognition index: bag-of-features histograms of different lengths");
  }
  if (!entries_.empty() && !e.hue.empty() && !entries_.front().hue.empty() &&
      e.hue.size() != entries_.front().hue.size())
    throw std::invalid_argument("recognition index: hue histograms of different lengths");
  const int id = static_cast<int>(entries_.size());
  for (const auto& [w, v] : e.bof) postings_[w].emplace_back(id, v);
  entries_.push_back(std::move(e));
}

RecognitionAnswer RecognitionIndex::Recognise(const Appearance& query, const RecognitionOptions& options) const {
  options.Check();
  Sparse bof;
  for (size_t w = 0; w < query.bof.size(); ++w)
    if (query.bof[w] > 0) bof.emplace_back(static_cast<int>(w), query.bof[w]);
  if (!query.bof.empty() && !postings_.empty() && query.bof.size() != postings_.size())
    throw std::invalid_argument("recognition: the query's vocabulary differs from the database's");
  return Search(bof, !query.bof.empty(), query.hue, options);
}

RecognitionAnswer RecognitionIndex::Search(const Sparse& bof, bool has_bof, const std::vector<float>& hue,
                                           const RecognitionOptions& options) const {
  RecognitionAnswer answer;
  if (entries_.empty()) return answer;
  // A query without words and without colour (a view with no features) has nothing to be
  // recognised by: no answer, rather than the first of the views it is equally far from.
  if (bof.empty() && (hue.empty() || AllZero(hue))) return answer;
  const size_t n = entries_.size();
  // Bag of features: shared words only (see the header).
  const bool query_bof = has_bof && !bof.empty() && !postings_.empty();
  std::vector<float> shared(query_bof ? n : 0, 0.0f);
  if (query_bof) {
    // Posting lists are in view order: with many views, each thread takes a range of views.
    const int stripes = n >= 20000 ? std::max(1, cv::getNumThreads()) : 1;
    cv::parallel_for_(cv::Range(0, stripes), [&](const cv::Range& r) {
      for (int t = r.start; t < r.end; ++t) {
        const int lo = static_cast<int>(n * t / stripes), hi = static_cast<int>(n * (t + 1) / stripes);
        for (const auto& [w, a] : bof) {
          const auto& list = postings_[w];
          auto it = stripes == 1 ? list.begin()
                                 : std::lower_bound(list.begin(), list.end(), lo,
                                                    [](const std::pair<int, float>& p, int v) { return p.first < v; });
          for (; it != list.end() && it->first < hi; ++it)
            shared[it->first] += 2.0f * a * it->second / (a + it->second);
        }
      }
    });
  }
  const bool query_hue = !hue.empty() && !AllZero(hue);
  const double w = options.bof_weight;

  const size_t m = static_cast<size_t>(std::max(options.k, options.best_objects));
  std::vector<ObjectMatch> top_objects;             // at most m, unsorted
  std::vector<std::pair<double, int>> top_entries;  // at most k
  auto bound = [&] {
    double b = std::numeric_limits<double>::infinity();
    if (top_objects.size() >= m) {
      b = 0;
      for (const auto& o : top_objects) b = std::max(b, o.distance);
    }
    if (static_cast<int>(top_entries.size()) >= options.k) {
      double e = 0;
      for (const auto& t : top_entries) e = std::max(e, t.first);
      b = std::max(b, e);
    }
    return b;
  };
  double prune = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const Entry& e = entries_[i];
    double d_bof = -1;
    if (has_bof && !postings_.empty() && !e.bof.empty())
      d_bof = query_bof ? std::clamp(1.0 - shared[i], 0.0, 1.0) : 1.0;
    else if (has_bof && !postings_.empty() && e.bof.empty())
      d_bof = bof.empty() ? 0.0 : 1.0;
    double d_hue = -1;
    const bool entry_hue = !e.hue.empty();
    if (!hue.empty() && entry_hue) {
      if (d_bof >= 0 && w * d_bof >= prune) continue;  // cannot enter the lists
      if (hue.size() != e.hue.size()) throw std::invalid_argument("recognition: hue histograms of different lengths");
      const bool entry_zero = AllZero(e.hue);
      if (!query_hue && entry_zero)
        d_hue = 0;
      else if (!query_hue || entry_zero)
        d_hue = 1;
      else
        d_hue = std::min(1.0, 0.5 * DenseChi2(hue.data(), e.hue.data(), hue.size()));
    }
    const double d = Combine(d_bof, d_hue, w);
    if (d >= prune) continue;
    // Entries.
    if (static_cast<int>(top_entries.size()) < options.k) {
      top_entries.emplace_back(d, static_cast<int>(i));
    } else {
      auto worst = std::max_element(top_entries.begin(), top_entries.end());
      if (d < worst->first) *worst = {d, static_cast<int>(i)};
    }
    // Objects.
    auto it = std::find_if(top_objects.begin(), top_objects.end(),
                           [&](const ObjectMatch& o) { return o.object == e.object; });
    const ObjectMatch match{e.object, d, d_bof, d_hue, e.view};
    if (it != top_objects.end()) {
      if (d < it->distance) *it = match;
    } else if (top_objects.size() < m) {
      top_objects.push_back(match);
    } else {
      auto worst = std::max_element(top_objects.begin(), top_objects.end(),
                                    [](const ObjectMatch& a, const ObjectMatch& b) { return a.distance < b.distance; });
      if (d < worst->distance) *worst = match;
    }
    prune = bound();
  }
  std::sort(top_objects.begin(), top_objects.end(), [](const ObjectMatch& a, const ObjectMatch& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.object < b.object);
  });
  std::sort(top_entries.begin(), top_entries.end());
  if (top_entries.empty()) return answer;
  // Vote of the k nearest views.
  std::vector<std::pair<int64_t, std::pair<int, double>>> votes;  // object -> (count, summed distance)
  for (const auto& [d, id] : top_entries) {
    const int64_t obj = entries_[id].object;
    auto it = std::find_if(votes.begin(), votes.end(), [&](const auto& v) { return v.first == obj; });
    if (it == votes.end())
      votes.push_back({obj, {1, d}});
    else
      ++it->second.first, it->second.second += d;
  }
  const auto best = std::min_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
    if (a.second.first != b.second.first) return a.second.first > b.second.first;
    return a.second.second < b.second.second;
  });
  answer.object = best->first;
  answer.distance = top_entries.front().first;
  top_objects.resize(std::min(top_objects.size(), static_cast<size_t>(options.best_objects)));
  answer.nearest = std::move(top_objects);
  if (options.unknown_threshold >= 0 && answer.distance > options.unknown_threshold) {
    answer.unknown = true;
    answer.object = -1;
  }
  return answer;
}

std::vector<double> RecognitionIndex::KnownDistances(const RecognitionOptions& options) const {
  options.Check();
  std::vector<double> out;
  const size_t dims = postings_.size();
  auto dense = [&](const Sparse& s) {
    std::vector<float> d(dims, 0.0f);
    for (const auto& [w, v] : s) d[w] = v;
    return d;
  };
  // Views by object.
  std::vector<size_t> order(entries_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return entries_[a].object < entries_[b].object; });
  for (size_t s = 0; s < order.size();) {
    size_t t = s;
    while (t < order.size() && entries_[order[t]].object == entries_[order[s]].object) ++t;
    std::vector<Appearance> apps;
    for (size_t i = s; i < t; ++i) {
      const Entry& e = entries_[order[i]];
      Appearance a;
      if (dims > 0) a.bof = dense(e.bof);
      a.hue = e.hue;
      apps.push_back(std::move(a));
    }
    for (size_t i = s; i < t; ++i) {
      double nearest = std::numeric_limits<double>::infinity();
      for (size_t j = s; j < t; ++j)
        if (entries_[order[j]].group != entries_[order[i]].group)
          nearest = std::min(nearest, AppearanceDistance(apps[i - s], apps[j - s], options));
      if (std::isfinite(nearest)) out.push_back(nearest);
    }
    s = t;
  }
  return out;
}

double RecognitionIndex::LearnUnknownThreshold(const RecognitionOptions& options) const {
  const double known_quantile = options.known_quantile;
  auto d = KnownDistances(options);
  if (d.empty()) return -1;
  std::sort(d.begin(), d.end());
  const size_t i = std::min(d.size() - 1, static_cast<size_t>(std::ceil(known_quantile * d.size())) - 1);
  return d[i];
}

RecognitionAnswer Recogniser::Recognise(const std::string& representation, const Appearance& query) const {
  const auto it = index.find(representation);
  if (it == index.end() || it->second.empty()) return {};
  RecognitionOptions o = options;
  const auto t = unknown_threshold.find(representation);
  o.unknown_threshold = t == unknown_threshold.end() ? -1 : t->second;
  return it->second.Recognise(query, o);
}

std::string Recogniser::Name(int64_t object) const {
  if (object < 0) return "unknown";
  const auto it = names.find(object);
  return it == names.end() ? "object " + std::to_string(object) : it->second;
}

std::string Recogniser::AnswerName(const RecognitionAnswer& answer) const {
  if (answer.unknown) return "unknown";
  return answer.object < 0 ? "none" : Name(answer.object);
}

}  // namespace saccade
