// libFuzzer: the stack-up results database (stackup/store.hpp) as a damaged or hostile file.
// The input is the database; its study hash is set to the G78 study's before it is opened, so
// that the fuzzer reaches the rows (samples outside the study, wrong counts, NULLs, nested or
// non-numeric JSON) instead of stopping at the hash check.
#include <sqlite3.h>

#include <string>

#include "fuzz_common.hpp"
#include "gerosim/stackup/store.hpp"
#include "gerosim/stackup/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const gerosim::stackup::Study study = gerosim::stackup::load_study(gerosim::fuzz::workdir() / "g78_stackup.toml");
  const auto path = gerosim::fuzz::write_input(data, size, "results.sqlite");
  for (const char* suffix : {"-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
    const std::string sql = "UPDATE meta SET value = '" + study.sha256 + "' WHERE key = 'study_sha256'";
    sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  }
  sqlite3_close(db);
  gerosim::fuzz::expect_clean([&] {
    const gerosim::stackup::ResultStore store(path, study, gerosim::stackup::ResultStore::Mode::resume);
    (void)store.finished();
    (void)store.outcomes();
  });
  return 0;
}
