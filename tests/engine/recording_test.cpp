// Recording of a session through its ports and its replay: what was recorded comes back exactly,
// in order; a replay that is asked for something else says where it diverged; damaged recordings
// are refused with the file, the line and the problem.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "devices/camera/replay.h"
#include "engine/session/recording.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;

struct TempDir {
  std::string path;
  explicit TempDir(const std::string& name) : path(::testing::TempDir() + "/saccade_" + name) { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
};

RecordingHeader Header() {
  RecordingHeader h;
  h.initial = {0.1, 0.0, 0.0, 0.2, 0.1, -0.05, 0.05};
  for (auto& l : h.limits) l = {-0.5, 0.5, 1.0};
  h.head_directory = "/somewhere/head";
  h.world_from_base.translation() = Eigen::Vector3d(0, 0, 0.38);
  return h;
}

FrameResult Frames(int value, const JointState& q) {
  FrameResult r;
  r.ok = true;
  for (size_t c = 0; c < kNumCameras; ++c)
    r.frames.images[c] = cv::Mat(6, 8, CV_8UC3, cv::Scalar(value, static_cast<double>(c), 200));
  r.frames.joints = q;
  r.frames.timestamp_s = 0.5 * value;
  return r;
}

/// grab, inputs, move, grab, teacher, grab
void WriteSample(const std::string& dir) {
  SessionRecorder rec(dir, Header());
  rec.Grab(Frames(1, Header().initial));
  rec.Inputs(3, 2, true, false);
  JointState target = Header().initial;
  target[0] = 0.123456789012345678;
  rec.Move(target, {true, "", target, 0.25});
  rec.Grab(Frames(2, target));
  rec.Teach({1, Eigen::Vector3d(0.9, 0.1, 0.05), "move it"}, {true, "", "moved 'box' by 5 cm"});
  rec.Grab(Frames(3, target));
}

TEST(Recording, ReplaysWhatWasRecordedExactlyAndInOrder) {
  TempDir dir("recording_roundtrip");
  WriteSample(dir.path);
  ReplayDevices replay(dir.path);
  EXPECT_EQ(replay.recording().header.head_directory, "/somewhere/head");
  EXPECT_TRUE(replay.recording().header.world_from_base.isApprox(Header().world_from_base));
  ASSERT_NE(replay.Inputs(), nullptr);
  EXPECT_EQ(replay.Inputs()->hypothesis, 3);
  EXPECT_EQ(replay.Inputs()->pushes, 2);
  EXPECT_FALSE(replay.Inputs()->sff);
  EXPECT_EQ(replay.head().State(), Header().initial);
  const FrameResult first = replay.cameras().Grab();
  ASSERT_TRUE(first.ok) << first.error;
  EXPECT_EQ(first.frames.images[2].at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 200));  // lossless
  JointState target = Header().initial;
  target[0] = 0.123456789012345678;
  const HeadMoveResult move = replay.head().MoveTo(target);
  ASSERT_TRUE(move.ok) << move.error;
  EXPECT_EQ(replay.head().State()[0], target[0]) << "joint values round-trip to the last bit";
  EXPECT_DOUBLE_EQ(move.duration_s, 0.25);
  const FrameResult second = replay.cameras().Grab();
  EXPECT_EQ(second.frames.joints, target);
  const TeacherReply reply = replay.teacher().Move({1, Eigen::Vector3d::Zero(), ""});
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.note, "moved 'box' by 5 cm");
  EXPECT_TRUE(replay.cameras().Grab().ok);
  EXPECT_EQ(replay.position(), replay.recording().events.size());
  // Past the end.
  const FrameResult after = replay.cameras().Grab();
  EXPECT_FALSE(after.ok);
  EXPECT_NE(after.error.find("ends here"), std::string::npos) << after.error;
}

TEST(Recording, AReplayAskedForSomethingElseSaysWhereItDiverged) {
  TempDir dir("recording_diverged");
  WriteSample(dir.path);
  {
    ReplayDevices replay(dir.path);
    const HeadMoveResult move = replay.head().MoveTo(Header().initial);  // a grab was recorded first
    EXPECT_FALSE(move.ok);
    EXPECT_NE(move.error.find("events.jsonl:1: the replay diverged"), std::string::npos) << move.error;
  }
  {
    ReplayDevices replay(dir.path);
    ASSERT_TRUE(replay.cameras().Grab().ok);
    const HeadMoveResult move = replay.head().MoveTo(Header().initial);  // another posture
    EXPECT_FALSE(move.ok);
    EXPECT_NE(move.error.find("another posture"), std::string::npos) << move.error;
    EXPECT_NE(move.error.find("neck_pitch"), std::string::npos) << move.error;
  }
}

TEST(Recording, ARecordingIsNeverOverwritten) {
  TempDir dir("recording_twice");
  WriteSample(dir.path);
  try {
    SessionRecorder again(dir.path, Header());
    FAIL() << "a second recorder in the same folder was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("never overwritten"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(ReadRecording(dir.path));
}

/// Expects ReadRecording (or ReplayDevices) to refuse `dir` with a message containing `what`.
void ExpectRefused(const std::string& dir, const std::string& what) {
  try {
    ReplayDevices replay(dir);
    ADD_FAILURE() << "accepted " << dir;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(Recording, DamagedRecordingsAreRefusedWithTheFileTheLineAndTheProblem) {
  TempDir dir("recording_damaged");
  ExpectRefused(dir.path, "session.json: not found");
  WriteSample(dir.path);
  const fs::path events = fs::path(dir.path) / "events.jsonl";
  std::string text;
  {
    std::ifstream in(events);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // A line cut in half.
  {
    std::ofstream out(events);
    const size_t second = text.find('\n') + 1, third = text.find('\n', second) + 1;
    out << text.substr(0, third) << text.substr(third, 20) << "\n";
  }
  ExpectRefused(dir.path, "events.jsonl:3: damaged event");
  // An event of an unknown kind.
  {
    std::ofstream out(events);
    out << R"({"event": "dance", "ok": true})"
        << "\n";
  }
  ExpectRefused(dir.path, "events.jsonl:1: unknown event \"dance\"");
  // A missing image.
  {
    std::ofstream out(events);
    out << text;
  }
  fs::remove(fs::path(dir.path) / "frames" / "000002_foveal_left.png");
  ExpectRefused(dir.path, "000002_foveal_left.png: missing or not an image");
  // Another program's folder, and a newer version.
  const fs::path session = fs::path(dir.path) / "session.json";
  std::ofstream(session) << R"({"format": "something-else"})";
  ExpectRefused(dir.path, "not a Saccade recording");
  std::ofstream(session) << R"({"format": "saccade-recording", "version": 99})";
  ExpectRefused(dir.path, "recording version 99 is not supported");
  std::ofstream(session) << "{ not json";
  ExpectRefused(dir.path, "session.json: not valid JSON");
}

}  // namespace
}  // namespace saccade
