// Recognition on real photographs: COIL-100 (../shared/data/README.md), with its standard protocol:
// train on the views at 0, 20, ..., 340 degrees, test on 10, 30, ..., 350.

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "engine/recognition/image_views.h"
#include "engine/recognition/recognition.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

struct CoilImage {
  int object = 0, degrees = 0;
  Appearance appearance;  // BoF and hue
  bool train() const { return degrees % 20 == 0; }
};

class CoilRecognition : public ::testing::Test {
 protected:
  // Features of all 3,600 photographs and a vocabulary of the training views' descriptors
  // (subsampled to 40,000 of about 300,000 to keep the test short; with 100,000 the
  // combination's accuracy is 100 % instead of 99.8 %).
  static void SetUpTestSuite() {
    auto found = FindData("coil-100");
    if (!found) return;
    std::vector<std::pair<int, int>> names;
    for (int obj = 1; obj <= 100; ++obj)
      for (int deg = 0; deg < 360; deg += 10) names.emplace_back(obj, deg);
    std::vector<ImageView> views(names.size());
    std::vector<std::string> errors(names.size());
    const std::string dir = *found;
    cv::parallel_for_(cv::Range(0, static_cast<int>(names.size())), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) {
        const std::string path =
            dir + "/obj" + std::to_string(names[i].first) + "__" + std::to_string(names[i].second) + ".png";
        cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
        if (img.empty())
          errors[i] = path;
        else
          views[i] = ExtractImageView(img, ImageViewOptions{});
      }
    });
    for (const auto& e : errors)
      if (!e.empty()) {
        load_error_ = "cannot read " + e;
        return;
      }
    cv::Mat train;
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i].second % 20 == 0) train.push_back(views[i].descriptors);
    VocabularyOptions vo;
    vo.max_descriptors = 40000;
    const Vocabulary vocabulary = Vocabulary::Build(train, vo);
    images_ = new std::vector<CoilImage>(names.size());
    for (size_t i = 0; i < names.size(); ++i)
      (*images_)[i] = {names[i].first, names[i].second, Describe(vocabulary, views[i].descriptors, views[i].hue)};
  }
  static void TearDownTestSuite() {
    delete images_;
    images_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(load_error_.empty()) << load_error_;
    if (!images_) GTEST_SKIP() << "real data not found: " << DataDir() << "/coil-100";
  }

  struct Result {
    double known = 0;    // fraction of the known objects' test views recognised correctly
    double unknown = 0;  // fraction of the other objects' test views answered "unknown"
    double threshold = -1;
  };
  // The database holds the training views of the objects for which `known` holds.
  static Result Run(RecognitionOptions options, bool bof, bool hue, const std::function<bool(int)>& known,
                    bool reject = false) {
    auto part = [&](const Appearance& a) {
      Appearance p = a;
      if (!bof) p.bof.clear();
      if (!hue) p.hue.clear();
      return p;
    };
    RecognitionIndex index;
    for (size_t i = 0; i < images_->size(); ++i) {
      const auto& im = (*images_)[i];
      if (im.train() && known(im.object))
        index.Add(im.object, static_cast<int64_t>(i), static_cast<int64_t>(i), part(im.appearance));
    }
    Result r;
    if (reject) options.unknown_threshold = r.threshold = index.LearnUnknownThreshold(options);
    int known_n = 0, known_ok = 0, unknown_n = 0, unknown_ok = 0;
    for (const auto& im : *images_) {
      if (im.train()) continue;
      const auto a = index.Recognise(part(im.appearance), options);
      if (known(im.object)) {
        ++known_n;
        known_ok += a.object == im.object;
      } else {
        ++unknown_n;
        unknown_ok += a.unknown;
      }
    }
    r.known = known_n ? static_cast<double>(known_ok) / known_n : 0;
    r.unknown = unknown_n ? static_cast<double>(unknown_ok) / unknown_n : 0;
    return r;
  }

  static std::vector<CoilImage>* images_;
  static std::string load_error_;
};
std::vector<CoilImage>* CoilRecognition::images_ = nullptr;
std::string CoilRecognition::load_error_;

TEST_F(CoilRecognition, BagOfFeaturesWithHueReaches99PercentAndBeatsEitherAlone) {
  auto all = [](int) { return true; };
  const RecognitionOptions o;
  const double both = Run(o, true, true, all).known;
  const double bof = Run(o, true, false, all).known;
  const double hue = Run(o, false, true, all).known;
  std::printf("COIL-100, 1-NN, 1800 test views: BoF + hue %.2f %%, BoF alone %.2f %%, hue alone %.2f %%\n", 100 * both,
              100 * bof, 100 * hue);
  for (double w : {0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0}) {
    RecognitionOptions ow;
    ow.bof_weight = w;
    std::printf("  bof weight %.1f: %.2f %%\n", w, 100 * Run(ow, true, true, all).known);
  }
  EXPECT_GE(both, 0.99);
  EXPECT_GT(both, hue);
  EXPECT_GT(both, bof);
  EXPECT_GT(bof, 0.9);
  EXPECT_GT(hue, 0.9);
}

// Five folds: each holds the objects N with N % 5 == fold out of the database (20 of 100).
TEST_F(CoilRecognition, UnknownObjectsAreRejectedWhileKnownOnesAreRecognised) {
  auto fold_run = [](double quantile) {
    RecognitionOptions o;
    o.known_quantile = quantile;
    Result mean;
    mean.threshold = 0;
    for (int f = 0; f < 5; ++f) {
      const Result r = Run(
          o, true, true, [f](int obj) { return obj % 5 != f; }, true);
      mean.known += r.known / 5;
      mean.unknown += r.unknown / 5;
      mean.threshold += r.threshold / 5;
    }
    return mean;
  };
  std::printf("known quantile | threshold | known correct | unknown rejected\n");
  double previous_known = 0;
  for (double q : {0.5, 0.7, 0.8, 0.85, 0.9, 0.95, 0.98, 1.0}) {
    const Result r = fold_run(q);
    std::printf("%.2f | %.3f | %.2f %% | %.2f %%\n", q, r.threshold, 100 * r.known, 100 * r.unknown);
    EXPECT_GE(r.known, previous_known) << "a looser threshold cannot recognise fewer known objects";
    previous_known = r.known;
  }
  const Result def = fold_run(RecognitionOptions{}.known_quantile);
  EXPECT_GE(def.unknown, 0.80);
  EXPECT_GE(def.known, 0.95);
}

}  // namespace
}  // namespace saccade
