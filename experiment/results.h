#pragma once
// One seed's run as results.json holds it: written by the run, read back by the aggregate over
// seeds (each seed runs in a process of its own).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/protocol.h"

namespace saccade::experiment {

struct SeedRun {
  ExperimentOptions options;  ///< objects as their names (folder names), not paths
  ExperimentResult result;
  double wall_seconds = 0;
};

/// results.json: the protocol, the method, the rates, the features, every trial and look.
nlohmann::json ToJson(const SeedRun& run);
/// The inverse of ToJson (the fields the aggregate and the reports use); throws
/// std::runtime_error naming `source` and the field when the document is not a results.json.
SeedRun SeedRunFromJson(const nlohmann::json& doc, const std::string& source);
SeedRun ReadSeedRun(const std::string& path);

}  // namespace saccade::experiment
