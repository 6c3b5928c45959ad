#include "gerosim/stackup/store.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <nlohmann/json.hpp>

#include "gerosim/core/error.hpp"
#include "gerosim/core/json_limits.hpp"
#include "gerosim/core/version.hpp"

namespace gerosim::stackup {

namespace {

using json = nlohmann::json;

// Doubles as JSON numbers (shortest round-trip form: the values read back are bit-identical),
// NaN as null.
json numbers_json(const std::vector<double>& values) {
  json out = json::array();
  for (double v : values) out.push_back(std::isfinite(v) ? json(v) : json(nullptr));
  return out;
}

std::vector<double> numbers_from_json(const std::string& text) {
  // A damaged database must end in a clear error, not a stack overflow or "internal error".
  const json values = json_depth_within(text, 2) ? json::parse(text, nullptr, false) : json(json::value_t::discarded);
  if (!values.is_array())
    throw InputError(fmt::format("the results database holds '{}' where a list of numbers belongs: it is damaged; "
                                 "run the study again with --fresh",
                                 text.substr(0, 60)));
  std::vector<double> out;
  for (const json& v : values) {
    if (!v.is_null() && !v.is_number())
      throw InputError(fmt::format("the results database holds '{}' where a list of numbers belongs: it is damaged; "
                                   "run the study again with --fresh",
                                   text.substr(0, 60)));
    out.push_back(v.is_null() ? std::nan("") : v.get<double>());
  }
  return out;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

}  // namespace

struct ResultStore::Db {
  sqlite3* handle = nullptr;
  std::filesystem::path path;
  // What the study says a sample row must hold: a damaged or edited database is refused by
  // name, never exported with rows that fit no sample.
  int samples = 0;
  std::size_t inputs = 0, outputs = 0;
  [[noreturn]] void damaged(int sample, const std::string& what) const {
    throw InputError(fmt::format("{}: sample {} {}: the results database is damaged or from another study; run the "
                                 "study again with --fresh",
                                 path.string(), sample, what));
  }
  ~Db() {
    if (handle) sqlite3_close(handle);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(fmt::format("{}: {}: {}", path.string(), what, handle ? sqlite3_errmsg(handle) : "cannot open"));
  }
  void exec(const std::string& sql) {
    char* message = nullptr;
    if (sqlite3_exec(handle, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string text = message ? message : "unknown error";
      sqlite3_free(message);
      throw IoError(fmt::format("{}: {}: {}", path.string(), sql.substr(0, 40), text));
    }
  }
  // A prepared statement with RAII.
  struct Statement {
    sqlite3_stmt* s = nullptr;
    ~Statement() { sqlite3_finalize(s); }
  };
  Statement prepare(const std::string& sql) const {
    Statement st;
    if (sqlite3_prepare_v2(handle, sql.c_str(), -1, &st.s, nullptr) != SQLITE_OK) fail("cannot prepare " + sql.substr(0, 40));
    return st;
  }
  std::string meta(const std::string& key) const {
    Statement st = prepare("SELECT value FROM meta WHERE key = ?");
    sqlite3_bind_text(st.s, 1, key.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st.s) != SQLITE_ROW) return {};
    return reinterpret_cast<const char*>(sqlite3_column_text(st.s, 0));
  }
  void set_meta(const std::string& key, const std::string& value) {
    Statement st = prepare("INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
    sqlite3_bind_text(st.s, 1, key.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st.s, 2, value.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st.s) != SQLITE_DONE) fail("cannot write meta " + key);
  }
};

ResultStore::ResultStore(const std::filesystem::path& path, const Study& study, Mode mode)
    : db_(std::make_unique<Db>()), path_(path) {
  db_->path = path;
  db_->samples = study.samples;
  db_->inputs = study.parameters.size();
  db_->outputs = study.output_columns().size();
  const bool existed = std::filesystem::exists(path);
  if (mode == Mode::resume && !existed)
    throw InputError(fmt::format("{}: nothing to resume: the results database does not exist", path.string()));
  if (!path.parent_path().empty()) std::filesystem::create_directories(path.parent_path());
  if (sqlite3_open_v2(path.c_str(), &db_->handle, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK)
    db_->fail("cannot open the results database");
  sqlite3_busy_timeout(db_->handle, 10000);
  // WAL: a committed sample survives a killed process; readers (export) never block the run.
  db_->exec("PRAGMA journal_mode=WAL");
  db_->exec("PRAGMA synchronous=NORMAL");
  db_->exec("CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL)");
  db_->exec("CREATE TABLE IF NOT EXISTS samples(sample INTEGER PRIMARY KEY, status TEXT NOT NULL, reason TEXT NOT NULL,"
            " inputs TEXT NOT NULL, outputs TEXT NOT NULL, geometry_s REAL NOT NULL, solve_s REAL NOT NULL,"
            " worker TEXT NOT NULL, finished_utc TEXT NOT NULL)");
  const std::string stored_hash = db_->meta("study_sha256");
  if (mode == Mode::create) {
    if (!stored_hash.empty() && !finished().empty())
      throw InputError(fmt::format("{}: holds {} samples of an earlier run: use --resume to finish it, or --fresh to start over",
                                   path.string(), finished().size()));
    json parameters = json::array(), outputs = study.output_columns();
    for (const Parameter& p : study.parameters) parameters.push_back(p.name);
    db_->exec("BEGIN");
    db_->set_meta("study_sha256", study.sha256);
    db_->set_meta("study_path", study.path.string());
    db_->set_meta("study_name", study.name);
    db_->set_meta("samples", std::to_string(study.samples));
    db_->set_meta("parameters", parameters.dump());
    db_->set_meta("outputs", outputs.dump());
    db_->set_meta("created_utc", utc_now());
    db_->set_meta("gerosim_version", fmt::format("{} (git {})", version(), git_commit()));
    db_->exec("COMMIT");
  } else if (stored_hash != study.sha256) {
    throw InputError(fmt::format("{}: was made by another version of the study (SHA-256 {} here, {} in the database): "
                                 "the study, its case, CAD or operating files changed; run with --fresh to start over",
                                 path.string(), study.sha256.substr(0, 12), stored_hash.empty() ? "none" : stored_hash.substr(0, 12)));
  }
}

ResultStore::~ResultStore() = default;

std::set<int> ResultStore::finished() const {
  std::lock_guard lock(mutex_);
  std::set<int> done;
  Db::Statement st = db_->prepare("SELECT sample FROM samples");
  while (sqlite3_step(st.s) == SQLITE_ROW) done.insert(sqlite3_column_int(st.s, 0));
  return done;
}

void ResultStore::record(const SampleOutcome& o, const std::string& worker) {
  std::lock_guard lock(mutex_);
  Db::Statement st = db_->prepare(
      "INSERT INTO samples(sample, status, reason, inputs, outputs, geometry_s, solve_s, worker, finished_utc)"
      " VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)");
  const std::string inputs = numbers_json(o.inputs).dump(), outputs = numbers_json(o.outputs).dump(), when = utc_now();
  sqlite3_bind_int(st.s, 1, o.index);
  sqlite3_bind_text(st.s, 2, to_string(o.status), -1, SQLITE_STATIC);
  sqlite3_bind_text(st.s, 3, o.reason.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 4, inputs.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 5, outputs.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(st.s, 6, o.geometry_s);
  sqlite3_bind_double(st.s, 7, o.solve_s);
  sqlite3_bind_text(st.s, 8, worker.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 9, when.c_str(), -1, SQLITE_TRANSIENT);
  // A single INSERT is its own transaction in SQLite (autocommit).
  if (sqlite3_step(st.s) != SQLITE_DONE) db_->fail(fmt::format("cannot record sample {}", o.index));
}

std::vector<SampleOutcome> ResultStore::outcomes() const {
  std::lock_guard lock(mutex_);
  std::vector<SampleOutcome> out;
  Db::Statement st = db_->prepare("SELECT sample, status, reason, inputs, outputs, geometry_s, solve_s FROM samples ORDER BY sample");
  auto text = [&](int column) {
    const unsigned char* t = sqlite3_column_text(st.s, column);  // NULL in a damaged row
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  };
  int step = SQLITE_ROW;
  while ((step = sqlite3_step(st.s)) == SQLITE_ROW) {
    SampleOutcome o;
    const sqlite3_int64 index = sqlite3_column_int64(st.s, 0);
    if (index < 0 || index >= db_->samples)
      db_->damaged(static_cast<int>(std::clamp<sqlite3_int64>(index, -1, 1 << 30)),
                   fmt::format("is outside the study's {} samples", db_->samples));
    o.index = static_cast<int>(index);
    try {
      o.status = sample_status_from_string(text(1));
      o.inputs = numbers_from_json(text(3));
      o.outputs = numbers_from_json(text(4));
    } catch (const InputError& e) {
      db_->damaged(o.index, e.what());
    }
    o.reason = text(2);
    if (o.inputs.size() != db_->inputs || o.outputs.size() != db_->outputs)
      db_->damaged(o.index, fmt::format("holds {} inputs and {} outputs where the study has {} and {}", o.inputs.size(),
                                        o.outputs.size(), db_->inputs, db_->outputs));
    o.geometry_s = sqlite3_column_double(st.s, 5);
    o.solve_s = sqlite3_column_double(st.s, 6);
    out.push_back(std::move(o));
  }
  if (step != SQLITE_DONE) db_->fail("cannot read the samples");
  return out;
}

}  // namespace gerosim::stackup
