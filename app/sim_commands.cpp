// Subcommands that run on the simulated head: render, move.
#include <spdlog/spdlog.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <tuple>

#include "app/commands.h"
#include "app/output.h"
#include "devices/sim/renderer.h"
#include "devices/sim/scene.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/teacher.h"
#include "engine/geometry/head_model.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/perception.h"
#include "engine/session/look.h"
#include "engine/util/data_dir.h"

namespace saccade::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string DefaultScene() { return (fs::path(AssetsDir()) / "scenes" / "default.json").string(); }

/// The comma-separated numbers of a command-line option's value; `option` names it in messages.
std::vector<double> ParseNumbers(const std::string& text, const std::string& option) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument(option + ": '" + item + "' is not a number");
    }
  }
  return v;
}

JointState ParseJoints(const std::string& text) {
  const std::vector<double> v = ParseNumbers(text, "--joints");
  if (v.size() != kNumJoints)
    throw std::invalid_argument("--joints: expected 7 comma-separated values in radians (" + std::to_string(v.size()) +
                                " given)");
  JointState q{};
  std::copy(v.begin(), v.end(), q.begin());
  return q;
}

/// The --joints given (checked against the limits), or the scene's joint state.
JointState ChosenJoints(const std::string& joints, const sim::Scene& scene, const HeadModel& model) {
  if (joints.empty()) return scene.joints;
  const JointState q = ParseJoints(joints);
  model.CheckJointState(q);
  return q;
}

/// A false-colour picture of an id map, for people (the 16-bit map itself looks black).
cv::Mat IdsPicture(const cv::Mat& ids) {
  cv::Mat out(ids.size(), CV_8UC3);
  for (int y = 0; y < ids.rows; ++y) {
    for (int x = 0; x < ids.cols; ++x) {
      const uint16_t id = ids.at<uint16_t>(y, x);
      cv::Vec3b c(0, 0, 0);
      if (id == sim::kIdBackground) {
        c = cv::Vec3b(70, 70, 70);
      } else if (id > sim::kIdBackground) {
        const unsigned h = id * 2654435761u;
        c = cv::Vec3b(static_cast<uchar>(80 + (h & 0x7f)), static_cast<uchar>(80 + ((h >> 8) & 0x7f)),
                      static_cast<uchar>(80 + ((h >> 16) & 0x7f)));
      }
      out.at<cv::Vec3b>(y, x) = c;
    }
  }
  return out;
}

void RunRender(const std::string& scene_path, const std::string& joints, const std::string& head_dir,
               const std::string& out_dir) {
  const Head head = LoadHead(head_dir);
  sim::LoadedScene scene = sim::LoadSceneFile(scene_path, head.model);
  const JointState q = ChosenJoints(joints, scene.scene, head.model);
  sim::SceneRenderer renderer(scene, head);
  const sim::RenderedFrames frames = renderer.Render(q, true);
  fs::create_directories(out_dir);
  json cameras = json::object();
  for (CameraId c : kAllCameras) {
    const auto& r = frames.cameras[static_cast<size_t>(Index(c))];
    const std::string name = CameraName(c);
    WritePng(fs::path(out_dir) / (name + ".png"), r.color);
    WritePng(fs::path(out_dir) / (name + "_ids.png"), r.ids);
    WritePng(fs::path(out_dir) / (name + "_ids_vis.png"), IdsPicture(r.ids));
    cv::Mat depth_units;  // 0.1 mm per unit, 0 = nothing seen
    r.depth.convertTo(depth_units, CV_16U, 10000.0);
    WritePng(fs::path(out_dir) / (name + "_depth.png"), depth_units);
    const auto& k = head.intrinsics[static_cast<size_t>(Index(c))];
    cameras[name] = {{"image_width", k.width},
                     {"image_height", k.height},
                     {"fx", k.fx},
                     {"fy", k.fy},
                     {"cx", k.cx},
                     {"cy", k.cy},
                     {"distortion", k.distortion},
                     {"world_from_camera", Matrix(frames.world_from_camera[static_cast<size_t>(Index(c))])}};
  }
  json ids = json::object();
  ids["0"] = "nothing";
  ids["1"] = "background";
  for (size_t i = 0; i < scene.scene.objects.size(); ++i)
    ids[std::to_string(sim::ObjectId(i))] = scene.scene.objects[i].name;
  json info = {{"scene", scene_path},
               {"joints", q},
               {"joint_names", JointNames()},
               {"cameras", cameras},
               {"ids", ids},
               {"files",
                {{"color", "<camera>.png (BGR)"},
                 {"ids", "<camera>_ids.png (16-bit object id per pixel, see 'ids')"},
                 {"ids_vis", "<camera>_ids_vis.png (false colour)"},
                 {"depth", "<camera>_depth.png (16-bit, depth in units of 0.1 mm, 0 = nothing)"}}},
               {"render_ms", frames.timings.total_ms}};
  std::ofstream(fs::path(out_dir) / "cameras.json") << info.dump(2) << "\n";
  std::printf("rendered %zu objects for 4 cameras in %.0f ms; images in %s\n", scene.scene.objects.size(),
              frames.timings.total_ms, fs::absolute(out_dir).string().c_str());
}

void RunMove(const std::string& scene_path, const std::string& object, uint64_t seed, const std::string& head_dir,
             const std::string& out_path) {
  const Head head = LoadHead(head_dir);
  sim::LoadedScene scene = sim::LoadSceneFile(scene_path, head.model);
  Head placed = head;
  placed.world_from_base = scene.scene.WorldFromHeadBase();
  const Eigen::Vector3d viewer =
      0.5 * (placed.WorldFromCamera(CameraId::kPeripheralLeft, scene.scene.joints).translation() +
             placed.WorldFromCamera(CameraId::kPeripheralRight, scene.scene.joints).translation());
  const sim::TeacherMove move = sim::PlanTeacherMove(scene, object, seed, viewer);
  if (!move.ok) throw std::runtime_error(scene_path + ": " + move.error);
  sim::ApplyTeacherMove(scene, move);
  sim::SaveSceneAs(out_path, scene.scene, scene_path);
  std::printf("moved '%s' by %.1f cm and %.1f deg (from %.3f, %.3f to %.3f, %.3f); scene written to %s\n",
              object.c_str(), 100 * move.Shift(), move.Rotation() * 180 / M_PI, move.before.x, move.before.y,
              move.after.x, move.after.y, out_path.c_str());
}

cv::Scalar HypothesisColour(int id) {
  // Well-separated hues, full saturation, as BGR.
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((id * 47) % 180, 230, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

json HypothesisJson(const Hypothesis& h, const StereoMatchReport& stereo) {
  json points = json::array();
  for (int i : h.points) {
    const StereoMatch& m = stereo.matches[static_cast<size_t>(i)];
    points.push_back({{"left_px", {m.left_px.x, m.left_px.y}},
                      {"right_px", {m.right_px.x, m.right_px.y}},
                      {"world", Vec(m.point_in_world)}});
  }
  json j = {{"id", h.id}, {"kind", SurfaceName(h.kind)}, {"centroid", Vec(h.centroid)}, {"points", points}};
  if (h.kind == SurfaceKind::kPlane) j["plane"] = {{"normal", Vec(h.plane.normal)}, {"offset", h.plane.offset}};
  if (h.kind == SurfaceKind::kSphere) j["sphere"] = {{"centre", Vec(h.sphere.centre)}, {"radius", h.sphere.radius}};
  if (h.kind == SurfaceKind::kCylinder) {
    j["cylinder"] = {{"point_on_axis", Vec(h.cylinder.point_on_axis)},
                     {"axis", Vec(h.cylinder.axis)},
                     {"radius", h.cylinder.radius}};
  }
  return j;
}

/// Points of a cloud drawn over an image: hypotheses in colour with their ids at the projected
/// centroid, table points grey, the rest white.
cv::Mat DrawHypotheses(const cv::Mat& image, const StereoMatchReport& stereo, const std::vector<Hypothesis>& hypotheses,
                       const std::vector<int>& table, const PinholeCamera& camera,
                       const Isometry3d& world_from_camera) {
  cv::Mat out = image.clone();
  for (int i : table)
    cv::circle(out, stereo.matches[static_cast<size_t>(i)].left_px, 2, {150, 150, 150}, cv::FILLED, cv::LINE_AA);
  std::vector<char> in_hypothesis(stereo.matches.size(), 0);
  for (const auto& h : hypotheses)
    for (int i : h.points) in_hypothesis[static_cast<size_t>(i)] = 1;
  for (size_t i = 0; i < stereo.matches.size(); ++i) {
    if (!in_hypothesis[i]) cv::circle(out, stereo.matches[i].left_px, 2, {255, 255, 255}, 1, cv::LINE_AA);
  }
  for (const auto& h : hypotheses) {
    const cv::Scalar colour = h.kind == SurfaceKind::kFoveal ? cv::Scalar(0, 255, 255) : HypothesisColour(h.id);
    for (int i : h.points) {
      cv::circle(out, stereo.matches[static_cast<size_t>(i)].left_px, 3, colour, cv::FILLED, cv::LINE_AA);
      cv::circle(out, stereo.matches[static_cast<size_t>(i)].left_px, 3, {0, 0, 0}, 1, cv::LINE_AA);
    }
  }
  for (const auto& h : hypotheses) {
    const auto c = camera.Project(world_from_camera.inverse() * h.centroid);
    if (!c) continue;
    const cv::Point at(static_cast<int>(c->x()), static_cast<int>(c->y()));
    const std::string label = h.kind == SurfaceKind::kFoveal ? "foveal" : std::to_string(h.id);
    cv::putText(out, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 4, cv::LINE_AA);
    cv::putText(out, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.6, {255, 255, 255}, 1, cv::LINE_AA);
  }
  return out;
}

void RunHypotheses(const std::string& scene_path, const std::string& joints, const std::string& head_dir,
                   const std::string& out_dir) {
  Head head = LoadHead(head_dir);
  sim::LoadedScene scene = sim::LoadSceneFile(scene_path, head.model);
  const JointState q = ChosenJoints(joints, scene.scene, head.model);
  sim::SceneRenderer renderer(scene, head);
  const sim::RenderedFrames frames = renderer.Render(q, false);
  head.world_from_base = scene.scene.WorldFromHeadBase();
  const PerceptionOptions options;
  const StereoGeometry peripheral = HeadStereo(head, q, false), foveal = HeadStereo(head, q, true);
  const auto& cams = frames.cameras;
  const PeripheralPerception p = PerceivePeripheral(cams[Index(CameraId::kPeripheralLeft)].color,
                                                    cams[Index(CameraId::kPeripheralRight)].color, peripheral, options);
  const FovealPerception f = PerceiveFoveal(cams[Index(CameraId::kFovealLeft)].color,
                                            cams[Index(CameraId::kFovealRight)].color, foveal, options);
  fs::create_directories(out_dir);
  WritePng(fs::path(out_dir) / "peripheral_left_hypotheses.png",
           DrawHypotheses(cams[Index(CameraId::kPeripheralLeft)].color, p.cloud.stereo, p.hypotheses.hypotheses,
                          p.hypotheses.table.points, peripheral.left, peripheral.world_from_left));
  WritePng(fs::path(out_dir) / "foveal_left_hypothesis.png",
           DrawHypotheses(cams[Index(CameraId::kFovealLeft)].color, f.cloud.stereo, {f.hypothesis}, {}, foveal.left,
                          foveal.world_from_left));
  json hyps = json::array();
  for (const auto& h : p.hypotheses.hypotheses) hyps.push_back(HypothesisJson(h, p.cloud.stereo));
  const json doc = {{"scene", scene_path},
                    {"joints", q},
                    {"frame", "world: x forward from the head, y left, z up, table top at z = 0; metres"},
                    {"table",
                     {{"found", p.hypotheses.table.found},
                      {"normal", Vec(p.hypotheses.table.plane.normal)},
                      {"offset", p.hypotheses.table.plane.offset},
                      {"points", p.hypotheses.table.points.size()}}},
                    {"peripheral",
                     {{"points", p.cloud.stereo.matches.size()},
                      {"hypotheses", hyps},
                      {"unassigned", p.hypotheses.unassigned.size()},
                      {"ms", p.ms}}},
                    {"foveal",
                     {{"points", f.cloud.stereo.matches.size()},
                      {"hypothesis", HypothesisJson(f.hypothesis, f.cloud.stereo)},
                      {"ms", f.ms}}}};
  std::ofstream(fs::path(out_dir) / "hypotheses.json") << doc.dump(1) << "\n";
  std::printf("peripheral: %zu points, %zu hypotheses%s; foveal: %zu points; images and hypotheses.json in %s\n",
              p.cloud.stereo.matches.size(), p.hypotheses.hypotheses.size(),
              p.hypotheses.table.found ? " (table found)" : " (no table)", f.cloud.stereo.matches.size(),
              fs::absolute(out_dir).string().c_str());
}

Eigen::Vector3d ParsePoint(const std::string& text) {
  const std::vector<double> v = ParseNumbers(text, "--at");
  if (v.size() != 3) throw std::invalid_argument("--at: expected X,Y,Z in metres (world frame)");
  const Eigen::Vector3d p(v[0], v[1], v[2]);
  if (!p.allFinite()) throw std::invalid_argument("--at: the point must be finite");
  return p;
}

/// An image with the gaze target marked: a cross at the principal point (where the target
/// should be), a ring at the target's projection and the distance between them.
cv::Mat MarkTarget(const cv::Mat& image, const Head& head, CameraId camera, const JointState& q,
                   const Eigen::Vector3d& target) {
  cv::Mat out = image.clone();
  const auto& k = head.intrinsics[static_cast<size_t>(Index(camera))];
  const cv::Point2d centre(k.cx, k.cy);
  cv::drawMarker(out, centre, {255, 255, 0}, cv::MARKER_CROSS, 24, 1, cv::LINE_AA);
  const auto px = head.Camera(camera).Project(head.WorldFromCamera(camera, q).inverse() * target, 1e-6);
  std::string text = "target behind the camera";
  if (px) {
    const cv::Point2d at(px->x(), px->y());
    cv::circle(out, at, 9, {0, 0, 0}, 3, cv::LINE_AA);
    cv::circle(out, at, 9, {0, 0, 255}, 1, cv::LINE_AA);
    char buf[64];
    std::snprintf(buf, sizeof buf, "target %.2f px from centre", cv::norm(at - centre));
    text = buf;
  }
  cv::putText(out, CameraName(camera) + ": " + text, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(out, CameraName(camera) + ": " + text, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1,
              cv::LINE_AA);
  return out;
}

void RunLook(const std::string& scene_path, const std::string& joints, const std::string& head_dir,
             const std::string& at, int hypothesis_id, const std::string& out_dir) {
  if (at.empty() == (hypothesis_id < 0))
    throw std::invalid_argument("give exactly one of --at X,Y,Z and --hypothesis N");
  const std::optional<Eigen::Vector3d> point = at.empty() ? std::nullopt : std::optional(ParsePoint(at));
  Head head = LoadHead(head_dir);
  sim::LoadedScene scene = sim::LoadSceneFile(scene_path, head.model);
  const JointState start = ChosenJoints(joints, scene.scene, head.model);
  head.world_from_base = scene.scene.WorldFromHeadBase();
  sim::SceneRenderer renderer(scene, head);
  sim::SimHead actuator(head.model, start);
  sim::SimCameras cameras(renderer, actuator, false);
  fs::create_directories(out_dir);
  const FrameResult before = cameras.Grab();
  if (!before.ok) throw std::runtime_error(before.error);
  const auto& images = before.frames.images;
  LookReport look;
  json hypothesis_json = nullptr;
  if (hypothesis_id >= 0) {
    const StereoGeometry peripheral = HeadStereo(head, start, false);
    const PeripheralPerception p = PerceivePeripheral(images[Index(CameraId::kPeripheralLeft)],
                                                      images[Index(CameraId::kPeripheralRight)], peripheral, {});
    WritePng(fs::path(out_dir) / "peripheral_left_before.png",
             DrawHypotheses(images[Index(CameraId::kPeripheralLeft)], p.cloud.stereo, p.hypotheses.hypotheses,
                            p.hypotheses.table.points, peripheral.left, peripheral.world_from_left));
    look = LookAtHypothesis(head, actuator, cameras, p.hypotheses, hypothesis_id);
    for (const auto& h : p.hypotheses.hypotheses)
      if (h.id == hypothesis_id) hypothesis_json = HypothesisJson(h, p.cloud.stereo);
    if (hypothesis_json.is_null()) throw std::invalid_argument(scene_path + ": " + look.error);
  } else {
    const Eigen::Vector3d target = *point;
    WritePng(fs::path(out_dir) / "peripheral_left_before.png",
             MarkTarget(images[Index(CameraId::kPeripheralLeft)], head, CameraId::kPeripheralLeft, start, target));
    look = LookAt(head, actuator, cameras, target);
  }
  // The views where the head ended: after the saccade, or where it stayed.
  const FrameResult& after = look.frames.ok ? look.frames : before;
  json target_px = json::object();
  for (CameraId c : kAllCameras) {
    WritePng(fs::path(out_dir) / (CameraName(c) + ".png"),
             MarkTarget(after.frames.images[static_cast<size_t>(Index(c))], head, c, actuator.State(), look.target));
    const auto px = head.Camera(c).Project(head.WorldFromCamera(c, actuator.State()).inverse() * look.target, 1e-6);
    target_px[CameraName(c)] = px ? json{px->x(), px->y()} : json(nullptr);
  }
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  const json doc = {{"scene", scene_path},
                    {"frame", "world: x forward from the head, y left, z up, table top at z = 0; metres"},
                    {"target", Vec(look.target)},
                    {"hypothesis", hypothesis_json},
                    {"joint_names", JointNames()},
                    {"joints_before", look.before},
                    {"joints_solved", look.gaze.joints},
                    {"joints_after", actuator.State()},
                    {"reachable", look.gaze.reachable},
                    {"moved", look.moved},
                    {"message", look.error},
                    {"residual_px",
                     {{"foveal_left", finite_or_null(look.gaze.residual_px[0])},
                      {"foveal_right", finite_or_null(look.gaze.residual_px[1])}}},
                    {"target_px", target_px},
                    {"saccade_duration_s", look.move.duration_s},
                    {"solve_ms", look.gaze.ms},
                    {"iterations", look.gaze.iterations}};
  std::ofstream(fs::path(out_dir) / "look.json") << doc.dump(1) << "\n";
  if (!look.gaze.reachable) {
    throw std::runtime_error("target (" + std::to_string(look.target.x()) + ", " + std::to_string(look.target.y()) +
                             ", " + std::to_string(look.target.z()) + ") is unreachable: " + look.error +
                             (look.moved ? "; the head moved to the best posture found" : "; the head did not move") +
                             " (see " + (fs::path(out_dir) / "look.json").string() + ")");
  }
  if (!look.ok) throw std::runtime_error(look.error);
  std::printf(
      "looked at (%.3f, %.3f, %.3f): %.3f / %.3f px from the foveal centres, saccade %.0f ms, IK %.2f ms; "
      "images and look.json in %s\n",
      look.target.x(), look.target.y(), look.target.z(), look.gaze.residual_px[0], look.gaze.residual_px[1],
      1000 * look.move.duration_s, look.gaze.ms, fs::absolute(out_dir).string().c_str());
}

}  // namespace

constexpr const char* kRenderFooter =
    "\nWrites to --out, per camera (peripheral_left, peripheral_right, foveal_left, foveal_right): the\n"
    "colour image (NAME.png), the object id per pixel (NAME_ids.png, 16-bit; NAME_ids_vis.png in false\n"
    "colour) and the depth (NAME_depth.png, 16-bit, 0.1 mm units, 0 where nothing is); and cameras.json\n"
    "(intrinsics, world_from_camera of each camera, the joint state, the id legend).\n"
    "Joint order: neck_pitch, neck_roll, neck_yaw, head_tilt, eyes_tilt, left_eye_pan, right_eye_pan.\n"
    "Rendering needs an X display (xvfb-run -a on a headless machine).";
constexpr const char* kHypothesesFooter =
    "\nWrites to --out: peripheral_left_hypotheses.png (points coloured by hypothesis, ids at the\n"
    "centroids, table points grey), foveal_left_hypothesis.png and hypotheses.json (every hypothesis: id,\n"
    "surface kind and model, points with their image and world positions, centroid; the table plane).";

void RegisterSimCommands(CLI::App& app, std::vector<Command>& commands) {
  for (const auto& [name, help, out_dir, run] :
       {std::tuple{"render", "Render the four cameras of the simulated head, with ground truth", "saccade-render",
                   &RunRender},
        std::tuple{"hypotheses", "Object hypotheses in the peripheral and foveal views of a simulated scene",
                   "saccade-hypotheses", &RunHypotheses}}) {
    auto* sub = app.add_subcommand(name, help);
    sub->footer(std::string(name) == "render" ? kRenderFooter : kHypothesesFooter);
    auto scene = std::make_shared<std::string>(DefaultScene());
    auto joints = std::make_shared<std::string>();
    auto head = std::make_shared<std::string>(DefaultHeadDirectory());
    auto out = std::make_shared<std::string>(out_dir);
    sub->add_option("--scene", *scene, "scene file (JSON)")->capture_default_str();
    sub->add_option("--joints", *joints, "7 joint angles in radians, comma-separated (default: the scene's)");
    sub->add_option("--head", *head, "head description directory (URDF + calibration)")->capture_default_str();
    sub->add_option("--out", *out, "output directory")->capture_default_str();
    commands.push_back({sub, [=, fn = run] { fn(*scene, *joints, *head, *out); }});
  }
  {
    auto* sub = app.add_subcommand("move", "Let the simulated teacher move one object; write the new scene");
    sub->footer(
        "\nThe move is 3-10 cm, mainly across the line of sight, with a turn of up to 20 degrees about the\n"
        "vertical; never into another object or off the table. The same seed gives the same move.");
    auto scene = std::make_shared<std::string>(DefaultScene());
    auto object = std::make_shared<std::string>();
    auto seed = std::make_shared<uint64_t>(1);
    auto head = std::make_shared<std::string>(DefaultHeadDirectory());
    auto out = std::make_shared<std::string>();
    sub->add_option("--scene", *scene, "scene file (JSON)")->capture_default_str();
    sub->add_option("--object", *object, "name of the object to move")->required();
    sub->add_option("--seed", *seed, "seed of the teacher's move")->capture_default_str();
    sub->add_option("--head", *head, "head description directory (URDF + calibration)")->capture_default_str();
    sub->add_option("--out", *out, "scene file to write")->required();
    commands.push_back({sub, [=] { RunMove(*scene, *object, *seed, *head, *out); }});
  }
  {
    auto* sub = app.add_subcommand("look", "Saccade: centre a point or a hypothesis in both foveal cameras");
    sub->footer(
        "\nSolves the posture that centres the point (or the hypothesis's centroid) in both foveal cameras,\n"
        "moves the simulated head within its velocity limits and writes to --out the four views after the\n"
        "saccade (the target ringed, the image centre crossed), peripheral_left_before.png and look.json\n"
        "(target, joints before and after, residual in foveal pixels, reachable or not, duration, solve\n"
        "time). An unreachable target is reported with the best posture found and exit status 1; the head\n"
        "moves there only when that brings the target within 200 px of both foveal centres.");
    auto scene = std::make_shared<std::string>(DefaultScene());
    auto joints = std::make_shared<std::string>();
    auto head = std::make_shared<std::string>(DefaultHeadDirectory());
    auto at = std::make_shared<std::string>();
    auto hypothesis = std::make_shared<int>(-1);
    auto out = std::make_shared<std::string>("saccade-look");
    sub->add_option("--scene", *scene, "scene file (JSON)")->capture_default_str();
    sub->add_option("--joints", *joints, "7 joint angles in radians to start from (default: the scene's)");
    sub->add_option("--head", *head, "head description directory (URDF + calibration)")->capture_default_str();
    auto* at_opt = sub->add_option("--at", *at, "target X,Y,Z in metres, world frame");
    sub->add_option("--hypothesis", *hypothesis, "id of a peripheral hypothesis (see `saccade hypotheses`)")
        ->excludes(at_opt)
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--out", *out, "output directory")->capture_default_str();
    commands.push_back({sub, [=] { RunLook(*scene, *joints, *head, *at, *hypothesis, *out); }});
  }
}

}  // namespace saccade::app
