#pragma once
// Re-checking a database's recognition, for the operator: per representation, every stored view
// of one move (not the accumulated ones) is recognised against the views of the other recordings
// (sessions, photographs) only, leave-one-recording-out, with the database's unknown thresholds;
// the answers form a confusion matrix. A view's own session is left out because its other views
// share its features: recognising a view among them says nothing.

#include <functional>
#include <string>
#include <vector>

#include "engine/store/store.h"

namespace saccade {

struct ConfusionMatrix {
  std::string representation;
  std::vector<std::string> labels;       ///< the objects' names, then "unknown"
  std::vector<std::vector<int>> counts;  ///< [truth][answer], truth over the objects only
  int queries = 0, correct = 0;
  int skipped = 0;  ///< views whose object has no view from another recording (cannot be checked)
  double Accuracy() const { return queries > 0 ? static_cast<double>(correct) / queries : 0; }
};

/// One matrix per representation that holds views ("image", "peripheral", "foveal_rbmf",
/// "foveal_sff", in that order).
/// `progress`, when set, is called with the fraction done (0..1) after each recording checked.
std::vector<ConfusionMatrix> RecheckRecognition(const ObjectStore& store, const RecognitionOptions& options = {},
                                                const std::function<void(double)>& progress = {});

}  // namespace saccade
