#pragma once
// The object database (docs/architecture.md, Layers): one SQLite file holding the learned objects,
// their views (per view and accumulated, per representation) with the confirmed features
// (descriptor, image position, 3-D position in the object's frame, colour), the histograms, a
// thumbnail, the session that produced each view, the visual vocabulary and settings (the learned
// unknown thresholds).
//
// Safety:
// - The schema version is SQLite's `user_version`; `application_id` marks the file as Saccade's.
//   Older schemas are migrated in a transaction; a newer one is refused.
// - A file that is not an SQLite database, is empty, is shorter than its header says (truncated),
//   belongs to another program or fails `PRAGMA quick_check` is refused with StoreError naming the
//   file and the problem, and is never written to (every check happens before the first write).
// - Every write is one transaction (an object and all its views commit together or not at
//   all); the journal is WAL with synchronous=FULL, so a killed process loses nothing committed.
// - Bag-of-features histograms belong to the store's vocabulary: the store computes them itself
//   from the stored descriptors when a view is added and when the vocabulary changes.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/recognition/recognition.h"

struct sqlite3;

namespace saccade {

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What produced views.
enum class SessionKind {
  kImages,     ///< photographs (`saccade db learn-images`)
  kSimulated,  ///< a teaching session on the simulated head
  kReplay,     ///< a recorded session replayed
  kDevices     ///< a teaching session on a real head
};
/// "images", "simulated", "replay", "devices".
const char* SessionKindName(SessionKind kind);
/// The inverse of SessionKindName ("real", as databases of version 0.1 wrote, is kDevices);
/// nothing for any other name.
std::optional<SessionKind> SessionKindFromName(std::string_view name);

/// What produced views: a `saccade db learn-images` run, a teaching session.
struct SessionRecord {
  int64_t id = -1;
  SessionKind kind = SessionKind::kSimulated;
  std::string source;      ///< the folder, scene file or recording
  std::string parameters;  ///< JSON: the session's options whole (LearningOptions), and what the front end adds
  std::string created;     ///< UTC, ISO 8601 (set by the store)
};

/// Representations: photographs, and the three a session learns.
inline constexpr const char* kRepresentationNames[] = {"image", "peripheral", "foveal_rbmf", "foveal_sff"};
bool IsRepresentationName(const std::string& name);

struct ViewRecord {
  int64_t id = -1, object = -1, session = -1;
  std::string representation = "image";
  bool accumulated = false;  ///< the accumulated representation after `step` moves, or one view
  int step = 0;              ///< the move after which it was seen (0: before the first); photographs: 0
  std::string source;        ///< the photograph's path, or empty
  // The confirmed features, one per row / element.
  cv::Mat descriptors;                    ///< CV_32F x 128 (stored as 8-bit, rounded: SIFT's range is 0-255)
  std::vector<cv::Point2f> image;         ///< image position (left camera, or the photograph)
  std::vector<Eigen::Vector3f> position;  ///< in the object's frame, metres (empty for photographs)
  std::vector<cv::Vec3b> colour;          ///< BGR
  Appearance appearance;                  ///< hue set by the caller; bof computed by the store
  cv::Mat thumbnail;                      ///< BGR, small
  std::string created;
  int features() const { return descriptors.rows; }
};

struct ObjectInfo {
  int64_t id = -1;
  std::string name, created;
  int views = 0, features = 0;
};

class ObjectStore {
 public:
  static constexpr int kSchemaVersion = 1;
  static constexpr int32_t kApplicationId = 0x53434344;  // "SCCD"
  enum class Mode { kReadOnly, kReadWrite, kCreate };

  /// kCreate makes a new database when the file does not exist. Throws StoreError.
  ObjectStore(const std::string& path, Mode mode);
  ~ObjectStore();
  ObjectStore(const ObjectStore&) = delete;
  ObjectStore& operator=(const ObjectStore&) = delete;
  const std::string& path() const { return path_; }

  int64_t AddSession(SessionRecord session);
  /// A new object with its views, in one transaction. Throws StoreError when the name is taken.
  int64_t AddObject(const std::string& name, std::vector<ViewRecord> views);
  /// More views of an existing object, in one transaction.
  void AddViews(int64_t object, std::vector<ViewRecord> views);

  std::vector<ObjectInfo> Objects() const;
  /// By name, or by id when `name_or_id` is a number that no object has as its name.
  std::optional<ObjectInfo> FindObject(const std::string& name_or_id) const;
  /// By name only.
  std::optional<ObjectInfo> ObjectNamed(const std::string& name) const;
  /// Views of an object (with their features when `features` is set), in insertion order.
  std::vector<ViewRecord> Views(int64_t object, bool features) const;
  std::optional<SessionRecord> Session(int64_t id) const;

  void Rename(int64_t object, const std::string& name);
  /// Moves every view of `from` to `into` and deletes `from`.
  void Merge(int64_t from, int64_t into);
  void Delete(int64_t object);

  std::optional<Vocabulary> LoadVocabulary() const;
  /// Replaces the vocabulary and recomputes every stored view's bag of features, in one transaction.
  void SetVocabulary(const Vocabulary& vocabulary);
  /// Every stored descriptor (CV_32F), e.g. to build a vocabulary.
  cv::Mat AllDescriptors() const;

  std::optional<std::string> Setting(const std::string& key) const;
  void SetSetting(const std::string& key, const std::string& value);

  /// The views of one representation, for recognition. `group` of a view: its session, or the
  /// view itself for photographs (each photograph is its own recording).
  RecognitionIndex Index(const std::string& representation) const;
  /// The unknown threshold of `representation` stored by LearnUnknownThreshold (negative: none).
  double UnknownThreshold(const std::string& representation) const;
  /// Learns and stores the unknown threshold of `representation` (leave-one-out, see
  /// recognition.h); returns it (negative: not enough views).
  double LearnUnknownThreshold(const std::string& representation, const RecognitionOptions& options);
  /// The same for every representation: after any change of the stored views.
  void LearnUnknownThresholds(const RecognitionOptions& options = {});

  /// The vocabulary, every representation's views and thresholds, and the objects' names.
  Recogniser LoadRecogniser(const RecognitionOptions& options = {}) const;

  /// Writes the objects (all when `objects` is empty) with their views, features, hue histograms,
  /// thumbnails and sessions to a portable JSON file (bags of features are not written: they
  /// belong to a vocabulary and are recomputed on import).
  void Export(const std::vector<int64_t>& objects, const std::string& file) const;
  /// Reads an exported file; all objects commit together or, on any problem (a malformed file, a
  /// name already taken), none. Returns the new objects' ids.
  std::vector<int64_t> Import(const std::string& file);

 private:
  void Exec(const char* sql) const;
  void CheckBeforeWrites();
  std::optional<ObjectInfo> ObjectWhere(const char* condition, const std::string& value) const;
  void InsertViews(int64_t object, std::vector<ViewRecord>& views, const std::optional<Vocabulary>& vocabulary);
  [[noreturn]] void Fail(const std::string& what) const;

  std::string path_;
  sqlite3* db_ = nullptr;
  bool read_only_ = false;
};

}  // namespace saccade
