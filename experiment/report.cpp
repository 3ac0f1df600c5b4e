#include "experiment/report.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

namespace saccade::experiment {
namespace {

const char* kTitles[kNumRepresentations] = {"peripheral", "foveal (RBMF)", "foveal (SFF)"};
const cv::Scalar kColours[kNumRepresentations] = {cv::Scalar(40, 140, 240), cv::Scalar(200, 90, 30),
                                                  cv::Scalar(60, 170, 60)};

std::string Percent(double x) {
  char text[16];
  std::snprintf(text, sizeof text, "%.0f %%", 100 * x);
  return text;
}
std::string Fixed(double x, const char* format = "%.1f") {
  char text[32];
  std::snprintf(text, sizeof text, format, x);
  return text;
}

// One curve of the plot: a rate per step, with an optional band and drawn solid or dashed.
struct Curve {
  std::vector<double> rate, low, high;
  cv::Scalar colour;
  bool dashed = false;
};

void DashedLine(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour) {
  const double length = cv::norm(b - a);
  const int dashes = std::max(1, static_cast<int>(length / 8));
  for (int i = 0; i < dashes; i += 2) {
    const cv::Point p = a + (b - a) * (static_cast<double>(i) / dashes);
    const cv::Point q = a + (b - a) * (std::min(i + 1.0, static_cast<double>(dashes)) / dashes);
    cv::line(img, p, q, colour, 2, cv::LINE_AA);
  }
}

// Rates over the steps: axes, grid, the bands, one polyline per curve, a legend.
cv::Mat RatePlot(size_t steps, const std::vector<Curve>& curves, const std::vector<std::string>& caption) {
  const int w = 760, h = 470, left = 70, right = 60, top = 40, bottom = 90;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](size_t k, double v) {
    const double x = left + (steps > 1 ? static_cast<double>(k) / (steps - 1) : 0.0) * (w - left - right);
    const double y = top + (1.0 - v) * (h - top - bottom);
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  for (int t = 0; t <= 10; ++t) {
    const double v = t / 10.0;
    cv::line(img, px(0, v), px(steps - 1, v), cv::Scalar(225, 225, 225), 1);
    cv::putText(img, std::to_string(t * 10) + "%", px(0, v) + cv::Point(-55, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (size_t k = 0; k < steps; ++k) {
    const std::string label = k == 0 ? "initial" : "push " + std::to_string(k);
    cv::putText(img, label, px(k, 0) + cv::Point(-25, 25), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 40, 40), 1,
                cv::LINE_AA);
  }
  // The bands, blended so that overlapping ones stay visible.
  for (const Curve& c : curves) {
    if (c.low.size() != steps || c.high.size() != steps) continue;
    std::vector<cv::Point> band;
    for (size_t k = 0; k < steps; ++k) band.push_back(px(k, c.high[k]));
    for (size_t k = steps; k-- > 0;) band.push_back(px(k, c.low[k]));
    cv::Mat overlay = img.clone();
    cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{band}, c.colour, cv::LINE_AA);
    cv::addWeighted(overlay, 0.18, img, 0.82, 0, img);
  }
  cv::rectangle(img, px(0, 1), px(steps - 1, 0), cv::Scalar(0, 0, 0), 1);
  for (const Curve& c : curves) {
    for (size_t k = 0; k + 1 < c.rate.size() && k + 1 < steps; ++k) {
      if (c.dashed)
        DashedLine(img, px(k, c.rate[k]), px(k + 1, c.rate[k + 1]), c.colour);
      else
        cv::line(img, px(k, c.rate[k]), px(k + 1, c.rate[k + 1]), c.colour, 2, cv::LINE_AA);
    }
    for (size_t k = 0; k < c.rate.size() && k < steps; ++k)
      cv::circle(img, px(k, c.rate[k]), 4, c.colour, c.dashed ? 1 : cv::FILLED, cv::LINE_AA);
  }
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    const int x = left + 20 + static_cast<int>(r) * 220;
    cv::line(img, cv::Point(x, 22), cv::Point(x + 30, 22), kColours[r], 2);
    cv::putText(img, kTitles[r], cv::Point(x + 36, 27), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  for (size_t i = 0; i < caption.size(); ++i)
    cv::putText(img, caption[i], cv::Point(8, h - 12 - 20 * static_cast<int>(caption.size() - 1 - i)),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

std::vector<Curve> PaperCurves(size_t steps) {
  std::vector<Curve> curves;
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    Curve c;
    const auto& paper = PaperTableI().rate[r];
    c.rate.assign(paper.begin(), paper.begin() + static_cast<long>(std::min<size_t>(steps, paper.size())));
    c.colour = kColours[r];
    c.dashed = true;
    curves.push_back(c);
  }
  return curves;
}

std::string Header(int pushes, const std::vector<std::string>& last_columns) {
  std::ostringstream md;
  md << "| representation | initial hypothesis";
  for (int k = 1; k <= pushes; ++k) md << " | push " << k;
  for (const auto& column : last_columns) md << " | " << column;
  md << " |\n|---";
  for (size_t k = 0; k < static_cast<size_t>(pushes) + 1 + last_columns.size(); ++k) md << "|---";
  md << "|\n";
  return md.str();
}

std::string PaperRows(int pushes) {
  std::ostringstream md;
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    md << "| paper: " << kTitles[r];
    for (int k = 0; k <= pushes; ++k)
      md << " | " << (k < 4 ? Percent(PaperTableI().rate[r][static_cast<size_t>(k)]) : std::string("-"));
    md << " | " << Fixed(PaperTableI().features_after_3[r], "%.0f") << " |\n";
  }
  return md.str();
}

// "a / b / c" of a tally's percentage per step after the moves.
std::string SharesAfterMoves(const std::vector<Tally>& tallies) {
  std::string out;
  for (size_t k = 1; k < tallies.size(); ++k) out += (k == 1 ? "" : " / ") + Percent(tallies[k].Rate());
  return out;
}

// The steps after the moves (1, 2, ...) pooled into one tally.
Tally AfterMoves(const std::vector<Tally>& tallies) {
  Tally after;
  for (size_t k = 1; k < tallies.size(); ++k) {
    after.successes += tallies[k].successes;
    after.trials += tallies[k].trials;
  }
  return after;
}

// "accumulated 230 of 239, moved segments 55 of 55": representation `r`'s trials after the moves
// by what the answer is of, each with its right answers.
std::string Sources(const Aggregate& a, size_t r) {
  std::string out;
  for (const auto& [source, tallies] : a.by_source) {
    const Tally after = AfterMoves(tallies[r]);
    if (after.trials == 0) continue;
    out += (out.empty() ? "" : ", ") + source + " " + std::to_string(after.successes) + " of " +
           std::to_string(after.trials);
  }
  return out.empty() ? "no trials" : out;
}

}  // namespace

const PaperTable& PaperTableI() {
  static const PaperTable table{{{{0.51, 0.52, 0.60, 0.62}, {0.60, 0.95, 0.95, 0.95}, {0.60, 1.00, 1.00, 1.00}}},
                                {32, 181, 227}};
  return table;
}

std::string SeedTable(const SeedRun& run) {
  const ExperimentOptions& o = run.options;
  const ExperimentResult& r = run.result;
  std::ostringstream md;
  md << Header(o.test_pushes, {"features after " + std::to_string(o.test_pushes) + " pushes",
                               "learned features after " + std::to_string(o.learn_pushes) + " pushes (after 3)"});
  for (size_t rep = 0; rep < kNumRepresentations; ++rep) {
    md << "| " << kTitles[rep];
    for (double x : r.rate[rep]) md << " | " << Percent(x);
    md << " | " << Fixed(r.features_after_last_push[rep]) << " | " << Fixed(r.learning.features[rep]) << " ("
       << Fixed(r.learning.features_after_3[rep]) << ") |\n";
  }
  // How many right answers after a push came from the view the head looked at, the object's
  // motion not being confirmed (the session's recognise_unconfirmed).
  std::array<std::vector<int>, kNumRepresentations> fallback;
  for (auto& f : fallback) f.assign(static_cast<size_t>(o.test_pushes) + 1, 0);
  for (const auto& t : r.trials)
    if (t.unconfirmed && t.correct) ++fallback[static_cast<size_t>(t.representation)][static_cast<size_t>(t.step)];
  md << "\nRight answers after each push from an unconfirmed view (the object's motion not confirmed: what the "
        "head looked at was recognised):";
  for (size_t rep = 1; rep < kNumRepresentations; ++rep) {
    md << (rep == 1 ? " " : "; ") << kTitles[rep];
    for (int k = 1; k <= o.test_pushes; ++k) md << (k == 1 ? " " : " / ") << fallback[rep][static_cast<size_t>(k)];
  }
  const int robot = r.TrialsChosenBy(ChosenBy::kRobot), no_object = r.IdleLooks(IdleLook::Seen::kNoObject);
  md << ".\n\n"
     << r.tested << " objects recognised (" << robot << " chosen by the robot, " << r.tested - robot
     << " shown by the teacher; " << r.idle_looks.size() << " looks made no trial, " << no_object
     << " of them at no object), method " << o.method.Name() << ", seed " << o.seed << ", "
     << static_cast<int>(run.wall_seconds) << " s.\n";
  return md.str();
}

cv::Mat SeedPlot(const SeedRun& run) {
  std::vector<Curve> curves;
  for (size_t r = 0; r < kNumRepresentations; ++r) curves.push_back({run.result.rate[r], {}, {}, kColours[r], false});
  return RatePlot(
      run.result.rate[0].size(), curves,
      {"recognition rate, method " + run.options.method.Name() + ", seed " + std::to_string(run.options.seed)});
}

std::string ConfusionCsv(const SeedRun& run, Representation rep) {
  std::map<std::string, std::map<std::string, int>> matrix;
  for (const auto& t : run.result.trials)
    if (t.step >= 1 && t.representation == rep) matrix[t.object][t.answer] += 1;
  std::vector<std::string> cols = run.options.objects;
  cols.push_back("unknown");
  cols.push_back("none");
  std::ostringstream csv;
  csv << "truth";
  for (const auto& c : cols) csv << "," << c;
  csv << "\n";
  for (const auto& truth : run.options.objects) {
    csv << truth;
    for (const auto& c : cols) {
      const auto& row = matrix[truth];
      const auto it = row.find(c);
      csv << "," << (it == row.end() ? 0 : it->second);
    }
    csv << "\n";
  }
  return csv.str();
}

// "93 % (86-97)": a rate with its 95 % Wilson interval; "-" for no trials.
std::string RateCell(const Tally& t) {
  if (t.trials == 0) return "-";
  const Interval ci = t.Wilson();
  return Percent(t.Rate()) + " (" + Fixed(100 * ci.low, "%.0f") + "-" + Fixed(100 * ci.high, "%.0f") + ")";
}

// One row per representation: its rate per step, with the interval (none for no trials at all).
std::string RateRows(const PerStep<Tally>& tallies, const std::string& prefix) {
  std::ostringstream md;
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    if (std::all_of(tallies[r].begin(), tallies[r].end(), [](const Tally& t) { return t.trials == 0; })) continue;
    md << "| " << prefix << kTitles[r];
    for (const Tally& t : tallies[r]) md << " | " << RateCell(t);
    md << " |\n";
  }
  return md.str();
}

std::string AggregateTable(const Aggregate& a) {
  std::ostringstream md;
  std::string seeds;
  for (uint64_t s : a.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
  const int trials = a.correct[0].empty() ? 0 : a.correct[0][0].trials;
  md << "Method " << a.method;
  if (a.method != "paper" && !a.additions_off.empty()) {
    md << " without";
    for (const auto& off : a.additions_off) md << " " << off;
  }
  md << "; seeds " << seeds << "; " << trials << " trials per cell; the rate with its 95 % Wilson interval.\n\n";
  md << Header(a.test_pushes, {"features after " + std::to_string(a.test_pushes) + " pushes"});
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    md << "| " << kTitles[r];
    for (const Tally& t : a.correct[r]) md << " | " << RateCell(t);
    md << " | " << Fixed(a.features[r].back()) << " |\n";
  }
  md << PaperRows(a.test_pushes);
  md << "\nAfter push 1 / 2 / ...: answers from an unconfirmed view (the move not validated): ";
  for (size_t r = 0; r < kNumRepresentations; ++r)
    md << (r == 0 ? "" : "; ") << kTitles[r] << " " << SharesAfterMoves(a.unconfirmed[r]);
  md << ". No answer (\"none\"): ";
  for (size_t r = 0; r < kNumRepresentations; ++r)
    md << (r == 0 ? "" : "; ") << kTitles[r] << " " << SharesAfterMoves(a.none[r]);
  md << ".\n\nWhat the answers after a push are of (the pushes together; right of the trials): ";
  for (size_t r = 0; r < kNumRepresentations; ++r) md << (r == 0 ? "" : "; ") << kTitles[r] << ": " << Sources(a, r);
  md << ".\n\n";
  md << "Trials: " << a.chosen_by_robot << " chosen by the robot, " << a.chosen_by_teacher
     << " shown by the teacher. Looks that made no trial: " << a.looks_at_no_object << " at no object, "
     << a.looks_at_tested_object << " at an object already tested.\n\n";
  md << "Apart by who chose the trial: the robot (the hypothesis it looked at, as in the paper; " << a.chosen_by_robot
     << " trials per cell) and the teacher (an object no look of the robot reached, shown by a "
     << "move; " << a.chosen_by_teacher << "):\n\n";
  md << Header(a.test_pushes, {});
  md << RateRows(a.correct_by_chooser[static_cast<size_t>(ChosenBy::kRobot)], "robot's, ");
  md << RateRows(a.correct_by_chooser[static_cast<size_t>(ChosenBy::kTeacher)], "teacher's, ");
  md << "\n";
  md << "Learning: " << a.learned << " objects learned, " << a.not_learned
     << " not; features per object after the last push (after 3): ";
  for (size_t r = 0; r < kNumRepresentations; ++r)
    md << (r == 0 ? "" : " / ") << Fixed(a.learned_features[r]) << " (" << Fixed(a.learned_features_after_3[r]) << ")";
  md << ".\n\n| object | peripheral | foveal (RBMF) | foveal (SFF) |\n|---|---|---|---|\n";
  for (const auto& [name, tallies] : a.per_object) {
    md << "| " << name;
    for (size_t r = 0; r < kNumRepresentations; ++r) {
      const Tally after = AfterMoves(tallies[r]);
      md << " | " << after.successes << " / " << after.trials;
    }
    md << " |\n";
  }
  md << "\n(per object: right answers after the pushes, over the seeds)\n";
  return md.str();
}

cv::Mat AggregatePlot(const Aggregate& a) {
  const size_t steps = static_cast<size_t>(a.test_pushes) + 1;
  std::vector<Curve> curves = PaperCurves(steps);
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    Curve c;
    c.colour = kColours[r];
    for (const Tally& t : a.correct[r]) {
      c.rate.push_back(t.Rate());
      c.low.push_back(t.Wilson().low);
      c.high.push_back(t.Wilson().high);
    }
    curves.push_back(c);
  }
  std::string seeds;
  for (uint64_t s : a.seeds) seeds += (seeds.empty() ? "" : ",") + std::to_string(s);
  return RatePlot(steps, curves,
                  {"recognition rate, method " + a.method + ", seeds " + seeds,
                   "bands: 95 % Wilson intervals; dashed, open circles: the paper's Table I"});
}

}  // namespace saccade::experiment
