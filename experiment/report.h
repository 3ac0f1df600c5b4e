#pragma once
// What `saccade experiment` writes beside results.json and aggregate.json: table.md laid out like
// the paper's Table I, recognition.png (the rates over the steps; for an aggregate with the 95 %
// intervals as bands and the paper's figures beside), the confusion matrices.

#include <array>
#include <opencv2/core.hpp>
#include <string>

#include "experiment/aggregate.h"
#include "experiment/results.h"

namespace saccade::experiment {

/// The paper's Table I (section VII): per representation, per step, the recognition rate; and
/// the features describing an object after 3 pushes in recognition.
struct PaperTable {
  std::array<std::array<double, 4>, kNumRepresentations> rate;
  std::array<double, kNumRepresentations> features_after_3;
};
const PaperTable& PaperTableI();

std::string SeedTable(const SeedRun& run);
cv::Mat SeedPlot(const SeedRun& run);
/// CSV, rows the truth, columns the answers (the objects, "unknown", "none"), after the moves.
std::string ConfusionCsv(const SeedRun& run, Representation r);

std::string AggregateTable(const Aggregate& a);
cv::Mat AggregatePlot(const Aggregate& a);

}  // namespace saccade::experiment
