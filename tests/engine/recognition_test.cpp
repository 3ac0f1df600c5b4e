// Recognition's parts on synthetic data with known answers.

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/recognition/image_views.h"
#include "engine/recognition/recognition.h"

namespace saccade {
namespace {

TEST(ChiSquare, IsZeroForEqualOneForDisjointAndSymmetric) {
  const std::vector<float> a{0.5f, 0.5f, 0, 0}, b{0, 0, 0.25f, 0.75f}, c{0.25f, 0.25f, 0.25f, 0.25f};
  EXPECT_DOUBLE_EQ(ChiSquare(a, a), 0);
  EXPECT_DOUBLE_EQ(ChiSquare(a, b), 1);
  EXPECT_DOUBLE_EQ(ChiSquare(a, c), ChiSquare(c, a));
  // 1/2 [2 (0.25^2 / 0.75) + 2 (0.25^2 / 0.25)] = 1/3
  EXPECT_NEAR(ChiSquare(a, c), 1.0 / 3.0, 1e-7);
  EXPECT_DOUBLE_EQ(ChiSquare(std::vector<float>(4, 0), a), 1);
  EXPECT_THROW(ChiSquare(a, {1.0f}), std::invalid_argument);
}

TEST(HueHistogram, PureColoursFallInTheirBinsAndGreyCountsNothing) {
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(0, 0, 255));  // red: hue 0
  const std::vector<cv::Point2f> pts{{30, 30}, {70, 30}, {50, 70}, {40, 50}};
  HueOptions o;
  o.bins = 12;  // 30 degrees each, centres at 15, 45, ...
  auto h = HueHistogram(img, pts, o);
  // Hue 0 lies between the centres of bins 11 (345) and 0 (15): shared equally.
  EXPECT_NEAR(h[0], 0.5, 1e-6);
  EXPECT_NEAR(h[11], 0.5, 1e-6);
  img.setTo(cv::Scalar(0, 255, 0));  // green: 120 degrees, between centres 105 (bin 3) and 135 (bin 4)
  h = HueHistogram(img, pts, o);
  EXPECT_NEAR(h[3] + h[4], 1.0, 1e-6);
  img.setTo(cv::Scalar(255, 128, 0));  // azure: 210 degrees, on bin 6's lower half / 7
  h = HueHistogram(img, pts, o);
  EXPECT_NEAR(h[6] + h[7], 1.0, 1e-6);
  img.setTo(cv::Scalar(128, 128, 128));
  h = HueHistogram(img, pts, o);
  for (float v : h) EXPECT_EQ(v, 0.0f);
}

TEST(HueHistogram, CountsOnlyTheEllipseOfThePoints) {
  // Left half blue, right half yellow; points in the left half only.
  cv::Mat img(100, 200, CV_8UC3, cv::Scalar(255, 0, 0));
  img(cv::Rect(100, 0, 100, 100)).setTo(cv::Scalar(0, 255, 255));
  std::vector<cv::Point2f> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(30.0f + 2 * i, 40.0f + (i % 5) * 4);
  HueOptions o;
  o.bins = 6;  // 60 degrees: yellow (60) between bins 0/1, blue (240) between bins 3/4
  const auto h = HueHistogram(img, pts, o);
  EXPECT_NEAR(h[3] + h[4], 1.0, 1e-6);
  const FeatureEllipse e = EllipseOfPoints(pts, o.ellipse_sigmas);
  EXPECT_TRUE(e.Contains(e.center.x, e.center.y));
  EXPECT_FALSE(e.Contains(150, 50));
}

TEST(HueHistogram, ChromaLevelsTellAPaleFromAVividObjectOfOneHue) {
  const std::vector<cv::Point2f> pts{{30, 30}, {70, 30}, {50, 70}, {40, 50}};
  // Yellow (hue 60) twice: vivid (chroma 1) and pale (R = G = 230, B = 200: chroma 30 / 255).
  const cv::Mat vivid(100, 100, CV_8UC3, cv::Scalar(0, 255, 255));
  const cv::Mat pale(100, 100, CV_8UC3, cv::Scalar(200, 230, 230));
  HueOptions o;
  o.bins = 6;  // yellow lies between the centres of bins 0 (30) and 1 (90)
  // Hue alone: the two are one colour.
  EXPECT_NEAR(ChiSquare(HueHistogram(vivid, pts, o), HueHistogram(pale, pts, o)), 0.0, 1e-6);
  o.chroma_bins = 3;  // level centres at chroma 1/6, 1/2, 5/6
  const auto hv = HueHistogram(vivid, pts, o), hp = HueHistogram(pale, pts, o);
  ASSERT_EQ(hv.size(), 18u);
  // Hue-major: bin i's level j is entry 3 i + j. Vivid is all in the top level, pale in the bottom.
  EXPECT_NEAR(hv[0 * 3 + 2] + hv[1 * 3 + 2], 1.0, 1e-6);
  EXPECT_NEAR(hp[0 * 3 + 0] + hp[1 * 3 + 0], 1.0, 1e-6);
  EXPECT_NEAR(ChiSquare(hv, hp), 1.0, 1e-6);
  // Chroma 1/3 (R = G = 255, B = 170) lies halfway between the centres of levels 0 and 1.
  const cv::Mat mid(100, 100, CV_8UC3, cv::Scalar(170, 255, 255));
  const auto hm = HueHistogram(mid, pts, o);
  EXPECT_NEAR(hm[0] + hm[3], 0.5, 1e-6);
  EXPECT_NEAR(hm[1] + hm[4], 0.5, 1e-6);
  // The ellipse of too few points: all zero, of the same length.
  EXPECT_EQ(HueHistogram(vivid, std::vector<cv::Point2f>{{1, 1}}, o), std::vector<float>(18, 0.0f));
  o.chroma_bins = 0;
  EXPECT_THROW(HueHistogram(vivid, pts, o), std::invalid_argument);
}

TEST(Vocabulary, KMeansFindsSeparatedClustersAndAssignsToTheNearest) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, 1);
  cv::Mat truth(4, 8, CV_32F), data(400, 8, CV_32F);
  for (int c = 0; c < 4; ++c)
    for (int j = 0; j < 8; ++j) truth.at<float>(c, j) = (j % 4 == c ? 100.0f : 0.0f) + 20.0f * c;
  for (int i = 0; i < 400; ++i)
    for (int j = 0; j < 8; ++j) data.at<float>(i, j) = truth.at<float>(i % 4, j) + noise(rng);
  VocabularyOptions o;
  o.words = 4;
  const Vocabulary v = Vocabulary::Build(data, o);
  ASSERT_EQ(v.size(), 4);
  const auto words = v.Assign(data);
  // Points of one true cluster share a word, and different clusters have different words.
  for (int i = 4; i < 400; ++i) EXPECT_EQ(words[i], words[i % 4]);
  EXPECT_NE(words[0], words[1]);
  EXPECT_NE(words[2], words[3]);
  const auto h = v.Histogram(data);
  for (float x : h) EXPECT_NEAR(x, 0.25, 1e-6);
  o.words = 500;
  EXPECT_THROW(Vocabulary::Build(data, o), std::invalid_argument);
}

std::vector<float> Normalised(std::vector<float> h) {
  float s = 0;
  for (float v : h) s += v;
  if (s > 0)
    for (auto& v : h) v /= s;
  return h;
}

TEST(RecognitionIndex, AgreesWithBruteForceAndVotes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  std::bernoulli_distribution sparse(0.1);
  auto random_appearance = [&] {
    Appearance a;
    a.bof.resize(200);
    for (auto& v : a.bof) v = sparse(rng) ? u(rng) : 0.0f;
    a.bof = Normalised(a.bof);
    a.hue.resize(16);
    for (auto& v : a.hue) v = u(rng);
    a.hue = Normalised(a.hue);
    return a;
  };
  std::vector<Appearance> stored;
  RecognitionIndex index;
  for (int i = 0; i < 300; ++i) {
    stored.push_back(random_appearance());
    index.Add(i / 3, i, i, stored.back());
  }
  RecognitionOptions o;
  o.bof_weight = 0.6;
  for (int q = 0; q < 50; ++q) {
    const Appearance query = random_appearance();
    double best = 2;
    int best_i = -1;
    for (int i = 0; i < 300; ++i) {
      const double d = AppearanceDistance(query, stored[i], o);
      if (d < best) best = d, best_i = i;
    }
    const auto a = index.Recognise(query, o);
    EXPECT_EQ(a.object, best_i / 3);
    EXPECT_NEAR(a.distance, best, 1e-5);
    ASSERT_EQ(a.nearest.size(), 5u);
    for (size_t k = 1; k < a.nearest.size(); ++k) EXPECT_LE(a.nearest[k - 1].distance, a.nearest[k].distance);
  }
  // A stored view is found at distance 0.
  const auto a = index.Recognise(stored[42], o);
  EXPECT_EQ(a.object, 14);
  EXPECT_NEAR(a.distance, 0, 1e-6);
}

TEST(RecognitionIndex, KNearestViewsVoteForTheirObject) {
  auto hue = [](float x) { return Appearance{{}, {x, 1 - x}, 0}; };
  RecognitionIndex index;
  index.Add(7, 0, 0, hue(0.52f));  // the single nearest view
  index.Add(8, 1, 1, hue(0.45f));
  index.Add(8, 2, 2, hue(0.44f));
  RecognitionOptions o;
  EXPECT_EQ(index.Recognise(hue(0.5f), o).object, 7);
  o.k = 3;
  const auto a = index.Recognise(hue(0.5f), o);
  EXPECT_EQ(a.object, 8);
  EXPECT_EQ(a.nearest.front().object, 7);  // the nearest object is still listed first
}

TEST(RecognitionIndex, AQueryWithNothingInItHasNoAnswer) {
  // A view without features: no words, a hue histogram of zeros. It is as far from every view,
  // and naming the first of them would be a guess.
  RecognitionIndex index;
  index.Add(7, 0, 0, Appearance{{0.f, 1.f}, {0.5f, 0.5f}, 0});
  index.Add(8, 1, 1, Appearance{{1.f, 0.f}, {0.2f, 0.8f}, 0});
  const RecognitionOptions o;
  for (const Appearance& empty : {Appearance{{0.f, 0.f}, {0.f, 0.f}, 0}, Appearance{{}, {}, 0}}) {
    const RecognitionAnswer a = index.Recognise(empty, o);
    EXPECT_EQ(a.object, -1);
    EXPECT_FALSE(a.unknown);
    EXPECT_TRUE(a.nearest.empty());
    EXPECT_EQ(Recogniser{}.AnswerName(a), "none");
  }
  // Colour alone, or words alone, still answer.
  EXPECT_EQ(index.Recognise(Appearance{{0.f, 0.f}, {0.2f, 0.8f}, 0}, o).object, 8);
  EXPECT_EQ(index.Recognise(Appearance{{0.f, 1.f}, {0.f, 0.f}, 0}, o).object, 7);
}

TEST(RecognitionIndex, UnknownThresholdIsTheQuantileOfLeaveOneOutDistances) {
  RecognitionIndex index;
  // Object 0: three views from different groups with known pairwise distances on the hue alone.
  auto hue = [](float x) { return Appearance{{}, {x, 1 - x}, 0}; };
  index.Add(0, 0, 100, hue(0.5f));
  index.Add(0, 1, 101, hue(0.6f));
  index.Add(0, 2, 101, hue(0.62f));  // same group as view 1: not its leave-one-out neighbour
  index.Add(1, 3, 102, hue(0.0f));   // a single group: skipped
  RecognitionOptions o;
  auto d = index.KnownDistances(o);
  ASSERT_EQ(d.size(), 3u);
  const double d01 = ChiSquare({0.5f, 0.5f}, {0.6f, 0.4f});
  const double d02 = ChiSquare({0.5f, 0.5f}, {0.62f, 0.38f});
  std::sort(d.begin(), d.end());
  EXPECT_NEAR(d[0], d01, 1e-6);  // view 0 -> view 1
  EXPECT_NEAR(d[1], d01, 1e-6);  // view 1 -> view 0
  EXPECT_NEAR(d[2], d02, 1e-6);  // view 2 -> view 0
  o.known_quantile = 1.0;
  EXPECT_NEAR(index.LearnUnknownThreshold(o), d02, 1e-6);
  o.unknown_threshold = d02;
  EXPECT_FALSE(index.Recognise(hue(0.5f), o).unknown);
  const auto far = index.Recognise(hue(0.3f), o);
  EXPECT_TRUE(far.unknown);
  EXPECT_EQ(far.object, -1);
  ASSERT_FALSE(far.nearest.empty());  // the nearest objects are still reported
}

}  // namespace
}  // namespace saccade
