// libFuzzer: object files for `saccade db import` (engine/store/store.cpp, ObjectStore::Import)
// into a fresh database. An import that succeeds must be readable back: every imported object
// lists, and exports again.
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "engine/store/store.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace saccade;
  const std::string file = fuzz::WriteScratch("objects.json", data, size);
  const std::string db = (fuzz::ScratchDir() / "objects.db").string();
  std::filesystem::remove(db);
  ObjectStore store(db, ObjectStore::Mode::kCreate);
  fuzz::ExpectParsedOrRefused(file, [&] {
    const std::vector<int64_t> ids = store.Import(file);
    if (store.Objects().size() != ids.size()) {
      std::fprintf(stderr, "fuzz: %s: imported %zu objects, the database lists %zu\n", file.c_str(), ids.size(),
                   store.Objects().size());
      std::abort();
    }
    store.Export(ids, (fuzz::ScratchDir() / "exported.json").string());
  });
  return 0;
}
