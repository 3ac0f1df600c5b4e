#include "engine/store/store.h"

#include "engine/util/name_table.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/util/base64.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kDims = 128;

std::string NowUtc() {
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// A prepared statement.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql, const std::string& path) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw StoreError(path + ": " + sqlite3_errmsg(db) + " (in: " + sql + ")");
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& Bind(int i, int64_t v) { return Check(sqlite3_bind_int64(s_, i, v)); }
  Stmt& Bind(int i, int v) { return Check(sqlite3_bind_int(s_, i, v)); }
  Stmt& Bind(int i, double v) { return Check(sqlite3_bind_double(s_, i, v)); }
  Stmt& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Stmt& BindBlob(int i, const void* data, size_t n) {
    if (n == 0) return Check(sqlite3_bind_null(s_, i));
    return Check(sqlite3_bind_blob(s_, i, data, static_cast<int>(n), SQLITE_TRANSIENT));
  }
  Stmt& BindNull(int i) { return Check(sqlite3_bind_null(s_, i)); }
  /// True while there is a row.
  bool Step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(path_ + ": " + sqlite3_errmsg(db_));
  }
  void Run() {
    while (Step()) {
    }
    sqlite3_reset(s_);
  }
  void Reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  int64_t Int(int c) const { return sqlite3_column_int64(s_, c); }
  double Real(int c) const { return sqlite3_column_double(s_, c); }
  bool Null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
  std::string Text(int c) const {
    const auto* t = sqlite3_column_text(s_, c);
    return t ? std::string(reinterpret_cast<const char*>(t), sqlite3_column_bytes(s_, c)) : std::string();
  }
  std::vector<uint8_t> Blob(int c) const {
    const auto* b = static_cast<const uint8_t*>(sqlite3_column_blob(s_, c));
    const int n = sqlite3_column_bytes(s_, c);
    return b ? std::vector<uint8_t>(b, b + n) : std::vector<uint8_t>();
  }

 private:
  Stmt& Check(int rc) {
    if (rc != SQLITE_OK) throw StoreError(path_ + ": " + sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  const std::string& path_;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back when left by an exception.
class Transaction {
 public:
  explicit Transaction(sqlite3* db, const std::string& path) : db_(db), path_(path) { Exec("BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void Commit() {
    Exec("COMMIT");
    done_ = true;
  }

 private:
  void Exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      std::string m = err ? err : "error";
      sqlite3_free(err);
      throw StoreError(path_ + ": " + m);
    }
  }
  sqlite3* db_;
  const std::string& path_;
  bool done_ = false;
};

// Schema migrations: kMigrations[v] takes a database of version v to v + 1.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE sessions(
  id INTEGER PRIMARY KEY, kind TEXT NOT NULL, source TEXT NOT NULL, parameters TEXT NOT NULL,
  created TEXT NOT NULL);
CREATE TABLE objects(id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, created TEXT NOT NULL);
CREATE TABLE views(
  id INTEGER PRIMARY KEY,
  object_id INTEGER NOT NULL REFERENCES objects(id) ON DELETE CASCADE,
  session_id INTEGER REFERENCES sessions(id),
  representation TEXT NOT NULL, accumulated INTEGER NOT NULL, step INTEGER NOT NULL,
  source TEXT NOT NULL, features INTEGER NOT NULL,
  bof BLOB, hue BLOB, thumbnail BLOB, created TEXT NOT NULL);
CREATE INDEX views_by_object ON views(object_id);
CREATE INDEX views_by_representation ON views(representation);
CREATE TABLE features(
  view_id INTEGER NOT NULL REFERENCES views(id) ON DELETE CASCADE, idx INTEGER NOT NULL,
  u REAL NOT NULL, v REAL NOT NULL, x REAL, y REAL, z REAL,
  b INTEGER NOT NULL, g INTEGER NOT NULL, r INTEGER NOT NULL, descriptor BLOB NOT NULL,
  PRIMARY KEY(view_id, idx)) WITHOUT ROWID;
CREATE TABLE vocabulary(
  id INTEGER PRIMARY KEY CHECK(id = 1), words INTEGER NOT NULL, dims INTEGER NOT NULL,
  centers BLOB NOT NULL, created TEXT NOT NULL);
CREATE TABLE settings(key TEXT PRIMARY KEY, value TEXT NOT NULL);
)sql",
};
static_assert(std::size(kMigrations) == ObjectStore::kSchemaVersion);

template <typename T>
std::vector<uint8_t> FloatsBlob(const std::vector<T>& v) {
  std::vector<uint8_t> b(v.size() * sizeof(float));
  for (size_t i = 0; i < v.size(); ++i) {
    const float f = static_cast<float>(v[i]);
    std::memcpy(b.data() + i * sizeof(float), &f, sizeof(float));
  }
  return b;
}

std::vector<float> BlobFloats(const std::vector<uint8_t>& b) {
  std::vector<float> v(b.size() / sizeof(float));
  if (!v.empty()) std::memcpy(v.data(), b.data(), v.size() * sizeof(float));
  return v;
}

std::vector<uint8_t> DescriptorBytes(const cv::Mat& descriptors, int row) {
  std::vector<uint8_t> b(kDims);
  const float* d = descriptors.ptr<float>(row);
  for (int j = 0; j < kDims; ++j) b[j] = cv::saturate_cast<uint8_t>(d[j]);
  return b;
}

std::vector<uint8_t> EncodePng(const cv::Mat& image) {
  std::vector<uint8_t> png;
  if (!image.empty()) cv::imencode(".png", image, png);
  return png;
}

uint32_t BigEndian32(const unsigned char* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3];
}

}  // namespace

namespace {
constexpr NamedValue<SessionKind> kSessionKinds[] = {{SessionKind::kImages, "images"},
                                                     {SessionKind::kSimulated, "simulated"},
                                                     {SessionKind::kReplay, "replay"},
                                                     {SessionKind::kDevices, "devices"}};
}  // namespace

const char* SessionKindName(SessionKind kind) { return NameIn(kSessionKinds, kind); }

std::optional<SessionKind> SessionKindFromName(std::string_view name) {
  if (name == "real") return SessionKind::kDevices;
  return ValueIn(kSessionKinds, name);
}

bool IsRepresentationName(const std::string& name) {
  return std::any_of(std::begin(kRepresentationNames), std::end(kRepresentationNames),
                     [&](const char* n) { return name == n; });
}

void ObjectStore::Fail(const std::string& what) const { throw StoreError(path_ + ": " + what); }

void ObjectStore::Exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string m = err ? err : "error";
    sqlite3_free(err);
    Fail(m);
  }
}

ObjectStore::ObjectStore(const std::string& path, Mode mode) : path_(path), read_only_(mode == Mode::kReadOnly) {
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (!exists && mode != Mode::kCreate) throw StoreError(path + ": no such database");
  bool fresh = false;
  if (exists) {
    if (!fs::is_regular_file(path, ec)) throw StoreError(path + ": not a regular file");
    const auto size = fs::file_size(path, ec);
    if (ec) throw StoreError(path + ": cannot read its size: " + ec.message());
    if (size == 0) throw StoreError(path + ": the file is empty (0 bytes), not a Saccade database");
    unsigned char header[100] = {};
    std::ifstream in(path, std::ios::binary);
    if (!in) throw StoreError(path + ": cannot be opened for reading");
    in.read(reinterpret_cast<char*>(header), sizeof header);
    if (in.gcount() < 100 || std::memcmp(header, "SQLite format 3", 16) != 0)
      throw StoreError(path +
                       ": not an SQLite database (the file's header is wrong): damaged or not a Saccade database");
    const uint32_t page_size_raw = (header[16] << 8) | header[17];
    const uint64_t page_size = page_size_raw == 1 ? 65536 : page_size_raw;
    const uint64_t pages = BigEndian32(header + 28);
    // The in-header size is valid when the change counter matches "version-valid-for".
    if (BigEndian32(header + 24) == BigEndian32(header + 92) && pages > 0 && page_size * pages > size)
      throw StoreError(path + ": truncated: " + std::to_string(size) + " bytes, its header says " +
                       std::to_string(page_size * pages));
  } else {
    fresh = true;
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw StoreError(path + ": the folder " + parent.string() + " does not exist");
  }
  if (!fresh) {
    // The checks run on a connection to the file as it is (immutable: no locks, no journal, no
    // side files), so that nothing is written next to a file that is then refused.
    std::string uri = "file:";
    for (char c : fs::absolute(path).string()) {
      if (c == '%' || c == '?' || c == '#') {
        char hex[4];
        std::snprintf(hex, sizeof hex, "%%%02X", static_cast<unsigned char>(c));
        uri += hex;
      } else {
        uri += c;
      }
    }
    uri += "?immutable=1";
    if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX, nullptr) !=
        SQLITE_OK) {
      const std::string m = db_ ? sqlite3_errmsg(db_) : "cannot open";
      sqlite3_close(db_);
      db_ = nullptr;
      throw StoreError(path + ": " + m);
    }
    try {
      CheckBeforeWrites();
    } catch (...) {
      sqlite3_close(db_);
      db_ = nullptr;
      throw;
    }
    sqlite3_close(db_);
    db_ = nullptr;
  }
  int flags = read_only_ ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (fresh) flags |= SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    const std::string m = db_ ? sqlite3_errmsg(db_) : "cannot open";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError(path + ": " + m);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    Exec("PRAGMA foreign_keys = ON");
    if (!read_only_) {
      Exec("PRAGMA journal_mode = WAL");
      Exec("PRAGMA synchronous = FULL");
      int version = 0;
      {
        Stmt s(db_, "PRAGMA user_version", path_);
        if (s.Step()) version = static_cast<int>(s.Int(0));
      }
      if (version < kSchemaVersion) {
        Transaction t(db_, path_);
        for (int v = version; v < kSchemaVersion; ++v) Exec(kMigrations[v]);
        Exec(("PRAGMA application_id = " + std::to_string(kApplicationId)).c_str());
        Exec(("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
        t.Commit();
      }
    }
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

void ObjectStore::CheckBeforeWrites() {
  auto pragma_int = [&](const char* sql) -> int64_t {
    try {
      Stmt s(db_, sql, path_);
      return s.Step() ? s.Int(0) : 0;
    } catch (const StoreError& e) {
      throw StoreError(std::string(e.what()) + " (damaged, or not a Saccade database)");
    }
  };
  const int64_t app = pragma_int("PRAGMA application_id");
  const int64_t version = pragma_int("PRAGMA user_version");
  if (app != kApplicationId) {
    bool empty_schema = false;
    {
      Stmt s(db_, "SELECT count(*) FROM sqlite_master", path_);
      empty_schema = s.Step() && s.Int(0) == 0;
    }
    if (!(app == 0 && version == 0 && empty_schema))
      Fail("an SQLite database of another program (application_id " + std::to_string(app) + "), not Saccade's");
  }
  if (version > kSchemaVersion)
    Fail("written by a newer Saccade (schema version " + std::to_string(version) + "; this one reads up to " +
         std::to_string(kSchemaVersion) + "): refused, and left unchanged");
  std::string check;
  try {
    Stmt s(db_, "PRAGMA quick_check", path_);
    while (s.Step()) {
      if (!check.empty()) check += "; ";
      check += s.Text(0);
      if (check.size() > 300) break;
    }
  } catch (const StoreError& e) {
    throw StoreError(std::string(e.what()) + " (damaged: refused, and left unchanged)");
  }
  if (check != "ok") Fail("damaged (" + check + "): refused, and left unchanged");
}

ObjectStore::~ObjectStore() {
  if (db_ && sqlite3_close(db_) != SQLITE_OK) std::fprintf(stderr, "close: %s\n", sqlite3_errmsg(db_));
}

int64_t ObjectStore::AddSession(SessionRecord session) {
  Stmt s(db_, "INSERT INTO sessions(kind, source, parameters, created) VALUES(?, ?, ?, ?)", path_);
  s.Bind(1, std::string(SessionKindName(session.kind)))
      .Bind(2, session.source)
      .Bind(3, session.parameters.empty() ? "{}" : session.parameters);
  s.Bind(4, NowUtc()).Run();
  return sqlite3_last_insert_rowid(db_);
}

void ObjectStore::InsertViews(int64_t object, std::vector<ViewRecord>& views,
                              const std::optional<Vocabulary>& vocabulary) {
  Stmt v(db_,
         "INSERT INTO views(object_id, session_id, representation, accumulated, step, source, features, bof, hue, "
         "thumbnail, created) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
         path_);
  Stmt f(db_, "INSERT INTO features(view_id, idx, u, v, x, y, z, b, g, r, descriptor) VALUES(?,?,?,?,?,?,?,?,?,?,?)",
         path_);
  const std::string now = NowUtc();
  for (auto& view : views) {
    if (!IsRepresentationName(view.representation)) Fail("unknown representation \"" + view.representation + "\"");
    const int n = view.descriptors.rows;
    if (n > 0 && (view.descriptors.type() != CV_32F || view.descriptors.cols != kDims))
      Fail("a view's descriptors must be CV_32F x 128");
    if (static_cast<int>(view.image.size()) != n || static_cast<int>(view.colour.size()) != n ||
        (!view.position.empty() && static_cast<int>(view.position.size()) != n))
      Fail("a view's feature arrays differ in length");
    view.appearance.features = n;
    view.appearance.bof = vocabulary ? vocabulary->Histogram(view.descriptors) : std::vector<float>();
    const auto bof = FloatsBlob(view.appearance.bof);
    const auto hue = FloatsBlob(view.appearance.hue);
    const auto png = EncodePng(view.thumbnail);
    v.Bind(1, object);
    if (view.session >= 0)
      v.Bind(2, view.session);
    else
      v.BindNull(2);
    v.Bind(3, view.representation).Bind(4, view.accumulated ? 1 : 0).Bind(5, view.step).Bind(6, view.source);
    v.Bind(7, n).BindBlob(8, bof.data(), bof.size()).BindBlob(9, hue.data(), hue.size());
    v.BindBlob(10, png.data(), png.size()).Bind(11, now).Run();
    v.Reset();
    view.id = sqlite3_last_insert_rowid(db_);
    view.object = object;
    view.created = now;
    for (int i = 0; i < n; ++i) {
      f.Bind(1, view.id).Bind(2, i).Bind(3, static_cast<double>(view.image[i].x));
      f.Bind(4, static_cast<double>(view.image[i].y));
      if (!view.position.empty()) {
        for (int k = 0; k < 3; ++k) f.Bind(5 + k, static_cast<double>(view.position[i][k]));
      } else {
        f.BindNull(5).BindNull(6).BindNull(7);
      }
      for (int k = 0; k < 3; ++k) f.Bind(8 + k, static_cast<int>(view.colour[i][k]));
      const auto d = DescriptorBytes(view.descriptors, i);
      f.BindBlob(11, d.data(), d.size()).Run();
      f.Reset();
    }
  }
}

int64_t ObjectStore::AddObject(const std::string& name, std::vector<ViewRecord> views) {
  if (name.empty()) Fail("an object needs a name");
  const auto vocabulary = LoadVocabulary();
  Transaction t(db_, path_);
  {
    Stmt e(db_, "SELECT id FROM objects WHERE name = ?", path_);
    e.Bind(1, name);
    if (e.Step()) Fail("an object named \"" + name + "\" exists already");
  }
  Stmt s(db_, "INSERT INTO objects(name, created) VALUES(?, ?)", path_);
  s.Bind(1, name).Bind(2, NowUtc()).Run();
  const int64_t id = sqlite3_last_insert_rowid(db_);
  InsertViews(id, views, vocabulary);
  t.Commit();
  return id;
}

void ObjectStore::AddViews(int64_t object, std::vector<ViewRecord> views) {
  const auto vocabulary = LoadVocabulary();
  Transaction t(db_, path_);
  {
    Stmt e(db_, "SELECT id FROM objects WHERE id = ?", path_);
    e.Bind(1, object);
    if (!e.Step()) Fail("no object with id " + std::to_string(object));
  }
  InsertViews(object, views, vocabulary);
  t.Commit();
}

std::vector<ObjectInfo> ObjectStore::Objects() const {
  std::vector<ObjectInfo> out;
  Stmt s(db_,
         "SELECT o.id, o.name, o.created, count(v.id), coalesce(sum(v.features), 0) FROM objects o "
         "LEFT JOIN views v ON v.object_id = o.id GROUP BY o.id ORDER BY o.name",
         path_);
  while (s.Step())
    out.push_back({s.Int(0), s.Text(1), s.Text(2), static_cast<int>(s.Int(3)), static_cast<int>(s.Int(4))});
  return out;
}

std::optional<ObjectInfo> ObjectStore::ObjectWhere(const char* condition, const std::string& value) const {
  const std::string sql =
      std::string(
          "SELECT o.id, o.name, o.created, count(v.id), coalesce(sum(v.features), 0) FROM objects o "
          "LEFT JOIN views v ON v.object_id = o.id WHERE ") +
      condition + " GROUP BY o.id";
  Stmt s(db_, sql.c_str(), path_);
  s.Bind(1, value);
  if (!s.Step()) return std::nullopt;
  return ObjectInfo{s.Int(0), s.Text(1), s.Text(2), static_cast<int>(s.Int(3)), static_cast<int>(s.Int(4))};
}

std::optional<ObjectInfo> ObjectStore::ObjectNamed(const std::string& name) const {
  return ObjectWhere("o.name = ?", name);
}

std::optional<ObjectInfo> ObjectStore::FindObject(const std::string& name_or_id) const {
  if (auto o = ObjectNamed(name_or_id)) return o;
  return ObjectWhere("CAST(o.id AS TEXT) = ?", name_or_id);
}

std::vector<ViewRecord> ObjectStore::Views(int64_t object, bool features) const {
  std::vector<ViewRecord> out;
  Stmt s(db_,
         "SELECT id, session_id, representation, accumulated, step, source, features, bof, hue, thumbnail, created "
         "FROM views WHERE object_id = ? ORDER BY id",
         path_);
  s.Bind(1, object);
  while (s.Step()) {
    ViewRecord v;
    v.id = s.Int(0);
    v.object = object;
    v.session = s.Null(1) ? -1 : s.Int(1);
    v.representation = s.Text(2);
    v.accumulated = s.Int(3) != 0;
    v.step = static_cast<int>(s.Int(4));
    v.source = s.Text(5);
    v.appearance.features = static_cast<int>(s.Int(6));
    v.appearance.bof = BlobFloats(s.Blob(7));
    v.appearance.hue = BlobFloats(s.Blob(8));
    const auto png = s.Blob(9);
    if (!png.empty()) v.thumbnail = cv::imdecode(png, cv::IMREAD_COLOR);
    v.created = s.Text(10);
    out.push_back(std::move(v));
  }
  if (features) {
    Stmt f(db_, "SELECT u, v, x, y, z, b, g, r, descriptor FROM features WHERE view_id = ? ORDER BY idx", path_);
    for (auto& v : out) {
      f.Bind(1, v.id);
      v.descriptors.create(0, kDims, CV_32F);
      std::vector<float> rows;
      bool positions = true;
      while (f.Step()) {
        v.image.emplace_back(static_cast<float>(f.Real(0)), static_cast<float>(f.Real(1)));
        if (f.Null(2)) {
          positions = false;
        } else {
          v.position.emplace_back(static_cast<float>(f.Real(2)), static_cast<float>(f.Real(3)),
                                  static_cast<float>(f.Real(4)));
        }
        v.colour.emplace_back(static_cast<uint8_t>(f.Int(5)), static_cast<uint8_t>(f.Int(6)),
                              static_cast<uint8_t>(f.Int(7)));
        const auto d = f.Blob(8);
        if (d.size() != kDims) Fail("a feature's descriptor has " + std::to_string(d.size()) + " bytes, not 128");
        for (uint8_t b : d) rows.push_back(b);
      }
      f.Reset();
      if (!positions) v.position.clear();
      if (!rows.empty())
        v.descriptors = cv::Mat(static_cast<int>(rows.size() / kDims), kDims, CV_32F, rows.data()).clone();
    }
  }
  return out;
}

std::optional<SessionRecord> ObjectStore::Session(int64_t id) const {
  Stmt s(db_, "SELECT kind, source, parameters, created FROM sessions WHERE id = ?", path_);
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  const std::optional<SessionKind> kind = SessionKindFromName(s.Text(0));
  if (!kind) Fail("session " + std::to_string(id) + " has an unknown kind \"" + s.Text(0) + "\"");
  return SessionRecord{id, *kind, s.Text(1), s.Text(2), s.Text(3)};
}

void ObjectStore::Rename(int64_t object, const std::string& name) {
  if (name.empty()) Fail("an object needs a name");
  Transaction t(db_, path_);
  {
    Stmt e(db_, "SELECT id FROM objects WHERE name = ? AND id != ?", path_);
    e.Bind(1, name).Bind(2, object);
    if (e.Step()) Fail("an object named \"" + name + "\" exists already");
  }
  Stmt s(db_, "UPDATE objects SET name = ? WHERE id = ?", path_);
  s.Bind(1, name).Bind(2, object).Run();
  if (sqlite3_changes(db_) != 1) Fail("no object with id " + std::to_string(object));
  t.Commit();
}

void ObjectStore::Merge(int64_t from, int64_t into) {
  if (from == into) Fail("cannot merge an object into itself");
  Transaction t(db_, path_);
  for (int64_t id : {from, into}) {
    Stmt e(db_, "SELECT id FROM objects WHERE id = ?", path_);
    e.Bind(1, id);
    if (!e.Step()) Fail("no object with id " + std::to_string(id));
  }
  Stmt m(db_, "UPDATE views SET object_id = ? WHERE object_id = ?", path_);
  m.Bind(1, into).Bind(2, from).Run();
  Stmt d(db_, "DELETE FROM objects WHERE id = ?", path_);
  d.Bind(1, from).Run();
  t.Commit();
}

void ObjectStore::Delete(int64_t object) {
  Transaction t(db_, path_);
  Stmt d(db_, "DELETE FROM objects WHERE id = ?", path_);
  d.Bind(1, object).Run();
  if (sqlite3_changes(db_) != 1) Fail("no object with id " + std::to_string(object));
  t.Commit();
}

std::optional<Vocabulary> ObjectStore::LoadVocabulary() const {
  Stmt s(db_, "SELECT words, dims, centers FROM vocabulary WHERE id = 1", path_);
  if (!s.Step()) return std::nullopt;
  const int words = static_cast<int>(s.Int(0)), dims = static_cast<int>(s.Int(1));
  const auto blob = s.Blob(2);
  if (words < 2 || dims != kDims || blob.size() != static_cast<size_t>(words) * dims * sizeof(float))
    Fail("the stored vocabulary is damaged (" + std::to_string(words) + " x " + std::to_string(dims) + ", " +
         std::to_string(blob.size()) + " bytes)");
  cv::Mat centers(words, dims, CV_32F);
  std::memcpy(centers.data, blob.data(), blob.size());
  return Vocabulary(centers);
}

void ObjectStore::SetVocabulary(const Vocabulary& vocabulary) {
  if (vocabulary.empty() || vocabulary.centers().cols != kDims) Fail("a vocabulary of 128-dimensional words is needed");
  Transaction t(db_, path_);
  Stmt s(db_, "INSERT OR REPLACE INTO vocabulary(id, words, dims, centers, created) VALUES(1, ?, ?, ?, ?)", path_);
  const cv::Mat& c = vocabulary.centers();
  s.Bind(1, c.rows).Bind(2, c.cols).BindBlob(3, c.data, c.total() * sizeof(float)).Bind(4, NowUtc()).Run();
  // Every view's bag of features under the new words.
  std::vector<int64_t> ids;
  {
    Stmt v(db_, "SELECT id FROM views", path_);
    while (v.Step()) ids.push_back(v.Int(0));
  }
  Stmt f(db_, "SELECT descriptor FROM features WHERE view_id = ? ORDER BY idx", path_);
  Stmt u(db_, "UPDATE views SET bof = ? WHERE id = ?", path_);
  for (int64_t id : ids) {
    f.Bind(1, id);
    std::vector<float> rows;
    while (f.Step())
      for (uint8_t b : f.Blob(0)) rows.push_back(b);
    f.Reset();
    cv::Mat d(static_cast<int>(rows.size() / kDims), kDims, CV_32F, rows.data());
    const auto bof = FloatsBlob(vocabulary.Histogram(rows.empty() ? cv::Mat() : d));
    u.BindBlob(1, bof.data(), bof.size()).Bind(2, id).Run();
    u.Reset();
  }
  Exec("DELETE FROM settings WHERE key LIKE 'unknown_threshold.%'");  // learned under the old words
  t.Commit();
}

cv::Mat ObjectStore::AllDescriptors() const {
  Stmt s(db_, "SELECT descriptor FROM features", path_);
  std::vector<float> rows;
  while (s.Step())
    for (uint8_t b : s.Blob(0)) rows.push_back(b);
  if (rows.empty()) return cv::Mat(0, kDims, CV_32F);
  return cv::Mat(static_cast<int>(rows.size() / kDims), kDims, CV_32F, rows.data()).clone();
}

std::optional<std::string> ObjectStore::Setting(const std::string& key) const {
  Stmt s(db_, "SELECT value FROM settings WHERE key = ?", path_);
  s.Bind(1, key);
  if (!s.Step()) return std::nullopt;
  return s.Text(0);
}

void ObjectStore::SetSetting(const std::string& key, const std::string& value) {
  Transaction t(db_, path_);
  Stmt s(db_, "INSERT OR REPLACE INTO settings(key, value) VALUES(?, ?)", path_);
  s.Bind(1, key).Bind(2, value).Run();
  t.Commit();
}

RecognitionIndex ObjectStore::Index(const std::string& representation) const {
  RecognitionIndex index;
  Stmt s(db_, "SELECT id, object_id, session_id, features, bof, hue FROM views WHERE representation = ? ORDER BY id",
         path_);
  s.Bind(1, representation);
  const bool photographs = representation == "image";
  while (s.Step()) {
    Appearance a;
    a.features = static_cast<int>(s.Int(3));
    a.bof = BlobFloats(s.Blob(4));
    a.hue = BlobFloats(s.Blob(5));
    const int64_t view = s.Int(0);
    const int64_t group = photographs || s.Null(2) ? -view - 1 : s.Int(2);
    try {
      index.Add(s.Int(1), view, group, a);
    } catch (const std::invalid_argument& e) {
      Fail("view " + std::to_string(view) + ": " + e.what());
    }
  }
  return index;
}

double ObjectStore::UnknownThreshold(const std::string& representation) const {
  const auto v = Setting("unknown_threshold." + representation);
  if (!v) return -1;
  try {
    return std::stod(*v);
  } catch (const std::exception&) {
    Fail("the setting unknown_threshold." + representation + " is not a number: " + *v);
  }
}

double ObjectStore::LearnUnknownThreshold(const std::string& representation, const RecognitionOptions& options) {
  const double t = Index(representation).LearnUnknownThreshold(options);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", t);
  SetSetting("unknown_threshold." + representation, buf);
  return t;
}

void ObjectStore::LearnUnknownThresholds(const RecognitionOptions& options) {
  for (const char* name : kRepresentationNames) LearnUnknownThreshold(name, options);
}

Recogniser ObjectStore::LoadRecogniser(const RecognitionOptions& options) const {
  Recogniser r;
  if (auto v = LoadVocabulary()) r.vocabulary = std::move(*v);
  r.options = options;
  for (const char* name : kRepresentationNames) {
    r.index[name] = Index(name);
    r.unknown_threshold[name] = UnknownThreshold(name);
  }
  for (const auto& o : Objects()) r.names[o.id] = o.name;
  return r;
}

// --- export / import -------------------------------------------------------------------------

void ObjectStore::Export(const std::vector<int64_t>& objects, const std::string& file) const {
  std::vector<ObjectInfo> chosen;
  const auto all = Objects();
  if (objects.empty()) {
    chosen = all;
  } else {
    for (int64_t id : objects) {
      auto it = std::find_if(all.begin(), all.end(), [&](const ObjectInfo& o) { return o.id == id; });
      if (it == all.end()) Fail("no object with id " + std::to_string(id));
      chosen.push_back(*it);
    }
  }
  json out = {{"format", "saccade-objects"}, {"version", 1}, {"objects", json::array()}};
  for (const auto& o : chosen) {
    json jo = {{"name", o.name}, {"created", o.created}, {"views", json::array()}};
    for (const auto& v : Views(o.id, true)) {
      json jv = {{"representation", v.representation},
                 {"accumulated", v.accumulated},
                 {"step", v.step},
                 {"source", v.source},
                 {"created", v.created},
                 {"hue", v.appearance.hue}};
      if (v.session >= 0) {
        if (const auto s = Session(v.session))
          jv["session"] = {{"kind", SessionKindName(s->kind)},
                           {"source", s->source},
                           {"parameters", s->parameters},
                           {"created", s->created}};
      }
      std::vector<uint8_t> desc;
      for (int i = 0; i < v.descriptors.rows; ++i) {
        const auto d = DescriptorBytes(v.descriptors, i);
        desc.insert(desc.end(), d.begin(), d.end());
      }
      json image = json::array(), colour = json::array(), position = json::array();
      for (size_t i = 0; i < v.image.size(); ++i) {
        image.push_back({v.image[i].x, v.image[i].y});
        colour.push_back({v.colour[i][0], v.colour[i][1], v.colour[i][2]});
        if (!v.position.empty()) position.push_back({v.position[i].x(), v.position[i].y(), v.position[i].z()});
      }
      jv["descriptors"] = Base64Encode(desc.data(), desc.size());
      jv["image"] = std::move(image);
      jv["colour"] = std::move(colour);
      jv["position"] = std::move(position);
      const auto png = EncodePng(v.thumbnail);
      jv["thumbnail"] = Base64Encode(png.data(), png.size());
      jo["views"].push_back(std::move(jv));
    }
    out["objects"].push_back(std::move(jo));
  }
  const std::string tmp = file + ".part";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw StoreError(file + ": cannot be written");
    f << out.dump();
    if (!f.flush()) throw StoreError(file + ": cannot be written");
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw StoreError(file + ": cannot be written: " + ec.message());
}

std::vector<int64_t> ObjectStore::Import(const std::string& file) {
  auto bad = [&](const std::string& what) -> StoreError { return StoreError(file + ": " + what); };
  std::ifstream f(file, std::ios::binary);
  if (!f) throw bad("cannot be opened");
  json in;
  try {
    in = json::parse(f);
  } catch (const json::exception& e) {
    throw bad(std::string("not valid JSON: ") + e.what());
  }
  if (!in.is_object() || in.value("format", "") != "saccade-objects")
    throw bad("not a Saccade objects file (\"format\" is not \"saccade-objects\")");
  if (!in.contains("version") || !in["version"].is_number_integer() || in["version"].get<int>() != 1)
    throw bad("unsupported version (this Saccade reads version 1)");
  if (!in.contains("objects") || !in["objects"].is_array()) throw bad("\"objects\" must be an array");
  struct Pending {
    std::string name;
    std::vector<ViewRecord> views;
    std::vector<std::optional<SessionRecord>> sessions;  // per view
  };
  std::vector<Pending> pending;
  for (size_t oi = 0; oi < in["objects"].size(); ++oi) {
    const json& jo = in["objects"][oi];
    const std::string where = "object " + std::to_string(oi);
    try {
      Pending p;
      p.name = jo.at("name").get<std::string>();
      if (p.name.empty()) throw bad(where + ": empty name");
      for (const json& jv : jo.at("views")) {
        ViewRecord v;
        std::optional<SessionRecord> s;
        v.representation = jv.at("representation").get<std::string>();
        if (!IsRepresentationName(v.representation))
          throw bad(where + ": unknown representation \"" + v.representation + "\"");
        v.accumulated = jv.at("accumulated").get<bool>();
        v.step = jv.at("step").get<int>();
        v.source = jv.at("source").get<std::string>();
        v.appearance.hue = jv.at("hue").get<std::vector<float>>();
        for (float h : v.appearance.hue)
          if (!std::isfinite(h) || h < 0 || h > 1) throw bad(where + ": a hue bin outside [0, 1]");
        const auto desc = Base64Decode(jv.at("descriptors").get<std::string>());
        if (desc.size() % kDims != 0) throw bad(where + ": descriptors are not a multiple of 128 bytes");
        const int n = static_cast<int>(desc.size() / kDims);
        v.descriptors.create(n, kDims, CV_32F);
        for (int i = 0; i < n * kDims; ++i) v.descriptors.ptr<float>()[i] = desc[i];
        const json& image = jv.at("image");
        const json& colour = jv.at("colour");
        const json& position = jv.at("position");
        if (static_cast<int>(image.size()) != n || static_cast<int>(colour.size()) != n ||
            (!position.empty() && static_cast<int>(position.size()) != n))
          throw bad(where + ": the feature arrays differ in length from the descriptors");
        for (int i = 0; i < n; ++i) {
          const auto uv = image[i].get<std::array<float, 2>>();
          const auto c = colour[i].get<std::array<int, 3>>();
          for (int k : c)
            if (k < 0 || k > 255) throw bad(where + ": a colour outside 0-255");
          if (!std::isfinite(uv[0]) || !std::isfinite(uv[1])) throw bad(where + ": an image position is not finite");
          v.image.emplace_back(uv[0], uv[1]);
          v.colour.emplace_back(static_cast<uint8_t>(c[0]), static_cast<uint8_t>(c[1]), static_cast<uint8_t>(c[2]));
          if (!position.empty()) {
            const auto x = position[i].get<std::array<float, 3>>();
            v.position.emplace_back(x[0], x[1], x[2]);
          }
        }
        const auto png = Base64Decode(jv.at("thumbnail").get<std::string>());
        if (!png.empty()) {
          v.thumbnail = cv::imdecode(png, cv::IMREAD_COLOR);
          if (v.thumbnail.empty()) throw bad(where + ": the thumbnail is not a readable image");
        }
        if (jv.contains("session")) {
          const json& js = jv["session"];
          const std::string kind = js.at("kind").get<std::string>();
          const std::optional<SessionKind> k = SessionKindFromName(kind);
          if (!k) throw bad(where + ": unknown session kind \"" + kind + "\"");
          s = SessionRecord{};
          s->kind = *k;
          s->source = js.at("source").get<std::string>();
          s->parameters = js.at("parameters").get<std::string>();
        }
        p.views.push_back(std::move(v));
        p.sessions.push_back(std::move(s));
      }
      pending.push_back(std::move(p));
    } catch (const json::exception& e) {
      throw bad(where + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      throw bad(where + ": " + e.what());
    }
  }
  const auto vocabulary = LoadVocabulary();
  std::vector<int64_t> ids;
  Transaction t(db_, path_);
  for (auto& p : pending) {
    {
      Stmt e(db_, "SELECT id FROM objects WHERE name = ?", path_);
      e.Bind(1, p.name);
      if (e.Step()) throw bad("an object named \"" + p.name + "\" exists already in " + path_ + ": nothing imported");
    }
    Stmt s(db_, "INSERT INTO objects(name, created) VALUES(?, ?)", path_);
    s.Bind(1, p.name).Bind(2, NowUtc()).Run();
    const int64_t id = sqlite3_last_insert_rowid(db_);
    // One session record per distinct exported session.
    std::vector<std::pair<std::string, int64_t>> sessions;
    for (size_t i = 0; i < p.views.size(); ++i) {
      if (!p.sessions[i]) continue;
      const SessionRecord& sr = *p.sessions[i];
      const std::string key = std::string(SessionKindName(sr.kind)) + "\n" + sr.source + "\n" + sr.parameters;
      auto it = std::find_if(sessions.begin(), sessions.end(), [&](const auto& k) { return k.first == key; });
      if (it == sessions.end()) {
        sessions.emplace_back(key, AddSession(sr));
        it = sessions.end() - 1;
      }
      p.views[i].session = it->second;
    }
    InsertViews(id, p.views, vocabulary);
    ids.push_back(id);
  }
  t.Commit();
  return ids;
}

}  // namespace saccade
