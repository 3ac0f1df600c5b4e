#pragma once
// Helpers for tests that use the real data beside the project (../shared/data/README.md).

#include <gtest/gtest.h>

#include <string>

#include "engine/util/data_dir.h"

/// Sets `var` to DataDir()/relative, or skips the test with a message naming the missing path.
#define SACCADE_REQUIRE_DATA(var, relative)                                                             \
  std::string var;                                                                                      \
  do {                                                                                                  \
    auto found_ = ::saccade::FindData(relative);                                                        \
    if (!found_) {                                                                                      \
      GTEST_SKIP() << "real data not found: " << ::saccade::DataDir() << "/" << (relative)              \
                   << " (fetch it with scripts/fetch-data.sh, or set SACCADE_DATA_DIR to where it is)"; \
    }                                                                                                   \
    var = *found_;                                                                                      \
  } while (0)
