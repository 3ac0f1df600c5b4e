// Recognition and the object database:
// - the vocabulary built from 100,000 real SIFT descriptors (COIL-100 photographs);
// - one photograph's appearance (features, bag of features, hue histogram);
// - a query against databases of 100, 1,000 and 10,000 objects with 1, 7 (what a session of 6
//   moves stores per representation: 6 views and the accumulation) or 18 views each
//   (synthetic views drawn like real ones: ~170 words per view from the real word frequencies of
//   COIL-100 under a 500-word vocabulary, hue histograms of real photographs);
// - writing objects to an SQLite database, with its size per object (real COIL-100 views, 18 per
//   object, as `saccade db learn-images` stores them).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "engine/recognition/image_views.h"
#include "engine/store/store.h"
#include "engine/util/data_dir.h"

namespace saccade {
namespace {

struct Coil {
  std::vector<cv::Mat> images;  // the first 600 photographs (objects 1-17)
  std::vector<ImageView> views;
  cv::Mat descriptors;  // all of theirs
  Vocabulary vocabulary;
  std::vector<double> word_frequency;  // under `vocabulary`
  std::string error;
  Coil() {
    const auto dir = FindData("coil-100");
    if (!dir) {
      error = "COIL-100 not found under " + DataDir();
      return;
    }
    for (int obj = 1; obj <= 17 && images.size() < 600; ++obj)
      for (int deg = 0; deg < 360 && images.size() < 600; deg += 10) {
        images.push_back(cv::imread(*dir + "/obj" + std::to_string(obj) + "__" + std::to_string(deg) + ".png"));
        if (images.back().empty()) {
          error = "cannot read COIL-100 images";
          return;
        }
      }
    for (const auto& im : images) {
      views.push_back(ExtractImageView(im, ImageViewOptions{}));
      descriptors.push_back(views.back().descriptors);
    }
    VocabularyOptions vo;
    vo.max_descriptors = 40000;
    vocabulary = Vocabulary::Build(descriptors, vo);
    word_frequency.assign(vocabulary.size(), 0);
    for (int w : vocabulary.Assign(descriptors)) word_frequency[w] += 1;
  }
};

const Coil& Data() {
  static const Coil coil;
  return coil;
}

void BM_VocabularyBuild(benchmark::State& state) {
  const Coil& c = Data();
  if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
  cv::Mat d = c.descriptors;
  while (d.rows < 100000) cv::vconcat(d, c.descriptors, d);  // ~100,000 descriptors (repeats beyond ~95,000)
  d = d.rowRange(0, 100000).clone();
  VocabularyOptions o;
  o.words = static_cast<int>(state.range(0));
  o.max_descriptors = 100000;
  for (auto _ : state) benchmark::DoNotOptimize(Vocabulary::Build(d, o));
  state.counters["descriptors"] = d.rows;
}
BENCHMARK(BM_VocabularyBuild)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_DescribePhotograph(benchmark::State& state) {
  const Coil& c = Data();
  if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
  size_t i = 0;
  for (auto _ : state) {
    const ImageView v = ExtractImageView(c.images[i++ % c.images.size()], ImageViewOptions{});
    benchmark::DoNotOptimize(Describe(c.vocabulary, v.descriptors, v.hue));
  }
}
BENCHMARK(BM_DescribePhotograph)->Unit(benchmark::kMillisecond);

Appearance SyntheticView(const Coil& c, std::mt19937& rng) {
  std::discrete_distribution<int> word(c.word_frequency.begin(), c.word_frequency.end());
  std::uniform_int_distribution<size_t> pick(0, c.views.size() - 1);
  Appearance a;
  a.bof.assign(c.vocabulary.size(), 0.0f);
  const int n = 170;
  for (int i = 0; i < n; ++i) a.bof[word(rng)] += 1.0f / n;
  a.hue = c.views[pick(rng)].hue;
  std::uniform_real_distribution<float> jitter(0.8f, 1.2f);
  float s = 0;
  for (auto& h : a.hue) s += (h *= jitter(rng));
  for (auto& h : a.hue) h /= s;
  a.features = n;
  return a;
}

void BM_RecognitionQuery(benchmark::State& state) {
  const Coil& c = Data();
  if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
  const int objects = static_cast<int>(state.range(0)), views = static_cast<int>(state.range(1));
  std::mt19937 rng(1);
  RecognitionIndex index;
  for (int o = 0; o < objects; ++o)
    for (int v = 0; v < views; ++v)
      index.Add(o, static_cast<int64_t>(o) * views + v, o * views + v, SyntheticView(c, rng));
  std::vector<Appearance> queries;
  for (int q = 0; q < 64; ++q) queries.push_back(SyntheticView(c, rng));
  RecognitionOptions options;
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(index.Recognise(queries[i++ % queries.size()], options));
  state.counters["stored_views"] = static_cast<double>(index.size());
}
BENCHMARK(BM_RecognitionQuery)
    ->ArgsProduct({{100, 1000, 10000}, {1, 7, 18}})
    ->ArgNames({"objects", "views"})
    ->Unit(benchmark::kMillisecond);

void BM_StoreWriteObject(benchmark::State& state) {
  const Coil& c = Data();
  if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
  const std::string path =
      (std::filesystem::temp_directory_path() / ("saccade_bench_" + std::to_string(getpid()) + ".db")).string();
  std::filesystem::remove(path);
  int objects = 0;
  {
    ObjectStore store(path, ObjectStore::Mode::kCreate);
    store.SetVocabulary(c.vocabulary);
    for (auto _ : state) {
      std::vector<ViewRecord> views;
      for (int v = 0; v < 18; ++v) {
        const size_t i = (static_cast<size_t>(objects) * 18 + v) % c.views.size();
        ViewRecord r;
        r.descriptors = c.views[i].descriptors;
        r.image = c.views[i].image;
        r.colour = c.views[i].colour;
        r.appearance.hue = c.views[i].hue;
        r.thumbnail = Thumbnail(c.images[i], r.image, 2.0);
        views.push_back(std::move(r));
      }
      store.AddObject("object " + std::to_string(objects++), std::move(views));
    }
  }
  state.counters["bytes_per_object"] = static_cast<double>(std::filesystem::file_size(path)) / objects;
  std::filesystem::remove(path);
}
BENCHMARK(BM_StoreWriteObject)->Unit(benchmark::kMillisecond)->Iterations(50);

}  // namespace
}  // namespace saccade

BENCHMARK_MAIN();
