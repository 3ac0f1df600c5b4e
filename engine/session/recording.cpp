#include "engine/session/recording.h"

#include "engine/util/name_table.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "engine/util/json_forms.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "saccade-recording";
constexpr int kVersion = 1;

json Joints(const JointState& q) { return json(std::vector<double>(q.begin(), q.end())); }

JointState ReadJoints(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != kNumJoints) throw std::runtime_error(where + ": expected 7 joint values");
  JointState q{};
  for (size_t i = 0; i < kNumJoints; ++i) {
    if (!j[i].is_number()) throw std::runtime_error(where + ": joint values must be numbers");
    q[i] = j[i].get<double>();
  }
  return q;
}

Isometry3d ReadMatrix(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4) throw std::runtime_error(where + ": expected a 4x4 matrix");
  Isometry3d t = Isometry3d::Identity();
  for (int r = 0; r < 4; ++r) {
    if (!j[static_cast<size_t>(r)].is_array() || j[static_cast<size_t>(r)].size() != 4)
      throw std::runtime_error(where + ": expected a 4x4 matrix");
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = j[static_cast<size_t>(r)][static_cast<size_t>(c)].get<double>();
  }
  return t;
}

constexpr NamedValue<RecordedEvent::Kind> kEventKinds[] = {{RecordedEvent::Kind::kGrab, "grab"},
                                                           {RecordedEvent::Kind::kMove, "move"},
                                                           {RecordedEvent::Kind::kTeacher, "teacher"},
                                                           {RecordedEvent::Kind::kInputs, "inputs"}};

}  // namespace

const char* EventName(RecordedEvent::Kind kind) { return NameIn(kEventKinds, kind); }

SessionRecorder::SessionRecorder(const std::string& directory, const RecordingHeader& header) : directory_(directory) {
  const fs::path dir(directory);
  if (fs::exists(dir / "events.jsonl") || fs::exists(dir / "session.json"))
    throw std::runtime_error(directory + ": already holds a recording (a recording is never overwritten)");
  std::error_code ec;
  fs::create_directories(dir / "frames", ec);
  if (ec) throw std::runtime_error(directory + ": cannot create the recording folder: " + ec.message());
  json limits_json = json::array();
  for (const auto& l : header.limits)
    limits_json.push_back({{"lower", l.lower}, {"upper", l.upper}, {"velocity", l.velocity}});
  const json session = {{"format", kFormat},
                        {"version", kVersion},
                        {"joint_names", JointNames()},
                        {"initial_joints", Joints(header.initial)},
                        {"limits", limits_json},
                        {"head_directory", header.head_directory},
                        {"world_from_base", MatrixJson(header.world_from_base)}};
  std::ofstream(dir / "session.json") << session.dump(1) << "\n";
  events_.open(dir / "events.jsonl");
  if (!events_) throw std::runtime_error(directory + ": cannot write events.jsonl");
}

void SessionRecorder::Write(const std::string& line) {
  events_ << line << "\n";
  events_.flush();  // a session that stops half-way keeps what it recorded
  if (!events_) throw std::runtime_error(directory_ + "/events.jsonl: write failed");
}

void SessionRecorder::Grab(const FrameResult& result) {
  json e = {{"event", EventName(RecordedEvent::Kind::kGrab)}, {"ok", result.ok}, {"error", result.error}};
  if (result.ok) {
    ++grabs_;
    json images = json::object();
    for (CameraId c : kAllCameras) {
      char name[64];
      std::snprintf(name, sizeof(name), "frames/%06d_%s.png", grabs_, CameraName(c).c_str());
      const cv::Mat& image = result.frames.images[static_cast<size_t>(Index(c))];
      if (!cv::imwrite((fs::path(directory_) / name).string(), image))
        throw std::runtime_error(directory_ + "/" + name + ": cannot write the image");
      images[CameraName(c)] = name;
    }
    e["images"] = images;
    e["joints"] = Joints(result.frames.joints);
    e["timestamp_s"] = result.frames.timestamp_s;
  }
  Write(e.dump());
}

void SessionRecorder::Move(const JointState& target, const HeadMoveResult& result) {
  Write(json{{"event", EventName(RecordedEvent::Kind::kMove)},
             {"target", Joints(target)},
             {"ok", result.ok},
             {"error", result.error},
             {"fault", result.fault},
             {"reached", Joints(result.reached)},
             {"duration_s", result.duration_s}}
            .dump());
}

void SessionRecorder::Teach(const TeacherRequest& request, const TeacherReply& reply) {
  Write(json{{"event", EventName(RecordedEvent::Kind::kTeacher)},
             {"push", request.push},
             {"target", {request.target.x(), request.target.y(), request.target.z()}},
             {"ok", reply.ok},
             {"error", reply.error},
             {"note", reply.note}}
            .dump());
}

void SessionRecorder::Inputs(int hypothesis, int pushes, bool rbmf, bool sff) {
  Write(json{
      {"event", EventName(RecordedEvent::Kind::kInputs)},
      {"ok", true},
      {"hypothesis", hypothesis},
      {"pushes", pushes},
      {"rbmf", rbmf},
      {"sff",
       sff}}.dump());
}

FrameResult RecordingFrameSource::Grab() {
  FrameResult r = inner_.Grab();
  recorder_.Grab(r);
  return r;
}

HeadMoveResult RecordingHead::MoveTo(const JointState& target) {
  HeadMoveResult r = inner_.MoveTo(target);
  recorder_.Move(target, r);
  return r;
}

TeacherReply RecordingTeacher::Move(const TeacherRequest& request) {
  TeacherReply r = inner_.Move(request);
  recorder_.Teach(request, r);
  return r;
}

namespace {

/// The header of a recording (session.json).
RecordingHeader ReadHeader(const std::string& directory, const std::string& session_path) {
  std::ifstream session_file(session_path);
  if (!session_file) throw std::runtime_error(session_path + ": not found (is " + directory + " a recording?)");
  json session;
  try {
    session = json::parse(session_file);
  } catch (const json::exception& e) {
    throw std::runtime_error(session_path + ": not valid JSON: " + e.what());
  }
  if (!session.is_object() || session.value("format", "") != kFormat)
    throw std::runtime_error(session_path + ": not a Saccade recording (\"format\" is not \"" + kFormat + "\")");
  if (session.value("version", 0) != kVersion)
    throw std::runtime_error(session_path + ": recording version " + session.value("version", json(0)).dump() +
                             " is not supported (this program reads version " + std::to_string(kVersion) + ")");
  RecordingHeader header;
  header.initial = ReadJoints(session.value("initial_joints", json()), session_path + ": initial_joints");
  header.head_directory = session.value("head_directory", "");
  header.world_from_base = ReadMatrix(session.value("world_from_base", json()), session_path + ": world_from_base");
  const json limits = session.value("limits", json());
  if (!limits.is_array() || limits.size() != kNumJoints)
    throw std::runtime_error(session_path + ": limits: expected 7 joint limits");
  for (size_t i = 0; i < kNumJoints; ++i) {
    try {
      header.limits[i] = {limits[i].at("lower").get<double>(), limits[i].at("upper").get<double>(),
                          limits[i].at("velocity").get<double>()};
    } catch (const json::exception& e) {
      throw std::runtime_error(session_path + ": limits[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return header;
}

RecordedEvent::Kind EventKind(const std::string& name) {
  if (const auto kind = ValueIn(kEventKinds, name)) return *kind;
  throw std::runtime_error("unknown event \"" + name + "\"");
}

/// One line of events.jsonl (`where` names it in errors); image paths are relative to `dir`.
RecordedEvent ReadEvent(const json& j, const fs::path& dir, const std::string& where) {
  RecordedEvent e;
  e.kind = EventKind(j.at("event").get<std::string>());
  e.ok = j.at("ok").get<bool>();
  e.error = j.value("error", "");
  switch (e.kind) {
    case RecordedEvent::Kind::kGrab:
      if (!e.ok) break;
      for (CameraId c : kAllCameras) {
        const std::string rel = j.at("images").at(CameraName(c)).get<std::string>();
        e.images[static_cast<size_t>(Index(c))] = (dir / rel).string();
      }
      e.joints = ReadJoints(j.at("joints"), where + ": joints");
      e.timestamp_s = j.value("timestamp_s", 0.0);
      break;
    case RecordedEvent::Kind::kMove:
      e.target = ReadJoints(j.at("target"), where + ": target");
      e.move.ok = e.ok;
      e.move.error = e.error;
      e.move.reached = ReadJoints(j.at("reached"), where + ": reached");
      e.move.duration_s = j.value("duration_s", 0.0);
      e.move.fault = j.value("fault", false);
      break;
    case RecordedEvent::Kind::kTeacher:
      e.push = j.at("push").get<int>();
      e.note = j.value("note", "");
      break;
    case RecordedEvent::Kind::kInputs:
      e.hypothesis = j.at("hypothesis").get<int>();
      e.pushes = j.at("pushes").get<int>();
      e.rbmf = j.at("rbmf").get<bool>();
      e.sff = j.at("sff").get<bool>();
      break;
  }
  return e;
}

}  // namespace

Recording ReadRecording(const std::string& directory) {
  const fs::path dir(directory);
  Recording rec;
  rec.directory = directory;
  rec.header = ReadHeader(directory, (dir / "session.json").string());
  const std::string events_path = (dir / "events.jsonl").string();
  std::ifstream events(events_path);
  if (!events) throw std::runtime_error(events_path + ": not found");
  std::string line;
  int number = 0;
  while (std::getline(events, line)) {
    ++number;
    if (line.empty()) continue;
    const std::string where = events_path + ":" + std::to_string(number);
    try {
      rec.events.push_back(ReadEvent(json::parse(line), dir, where));
      rec.events.back().line = number;
    } catch (const json::exception& ex) {
      throw std::runtime_error(where + ": damaged event: " + ex.what());
    } catch (const std::runtime_error& ex) {
      const std::string what = ex.what();
      throw std::runtime_error(what.rfind(events_path, 0) == 0 ? what : where + ": " + what);
    }
  }
  return rec;
}

}  // namespace saccade
