#include "ui/procedure_panel.h"

#include <imgui_stdlib.h>

#include <cmath>
#include <string>

#include "ui/layout.h"

namespace saccade::ui {
namespace {

const char* kSteps[] = {"form hypotheses and choose one", "look at it (saccade)", "the teacher moves it",
                        "follow and validate the move", "name and save it"};

int StepIndex(const LearningSnapshot* s, bool waiting) {
  if (!s) return -1;
  switch (s->step) {
    case LearningStep::kStart:
    case LearningStep::kHypotheses:
      return 0;
    case LearningStep::kReady:
      return waiting ? 2 : 1;
    case LearningStep::kTracked:
      return 3;
    case LearningStep::kDone:
      return 4;
    case LearningStep::kPaused:  // where it stopped: a pause in kReady came after the teacher's move
      return s->paused_in == LearningStep::kStart ? 0 : s->paused_in == LearningStep::kHypotheses ? 1 : 3;
    default:
      return -1;
  }
}

void ErrorBox(UiShared& shared, const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 110, 255));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
  Mark(shared, "error");
}

}  // namespace

void StartSession(PanelContext& c) {
  c.shared.selected_hypothesis = -1;
  c.shared.name.clear();
  c.controller.NewSession(c.shared.parameters);
}

void ProcedurePanel::Draw(PanelContext& c) {
  const ControllerState& st = c.state;
  const LearningSnapshot* snap = st.snapshot.get();
  PlaceWindow(Region::kProcedure, c.shared.tall_bottom);
  ImGui::Begin("Procedure", nullptr, kFixedWindow);

  // Where the session is.
  const int current = StepIndex(snap, st.waiting_for_teacher);
  for (int i = 0; i < 5; ++i) {
    const bool now = i == current;
    ImGui::PushStyleColor(ImGuiCol_Text, now ? IM_COL32(255, 230, 80, 255) : IM_COL32(170, 170, 170, 255));
    ImGui::Text("%s %d. %s", now ? ">" : " ", i + 1, kSteps[i]);
    ImGui::PopStyleColor();
  }
  if (snap) {
    const float fraction = snap->pushes > 0 ? static_cast<float>(snap->moves) / static_cast<float>(snap->pushes) : 0;
    char label[96];
    std::snprintf(label, sizeof label, "move %d of %d, %d validated", snap->moves, snap->pushes, snap->validated_moves);
    ImGui::ProgressBar(fraction, {-1, 0}, label);
    ImGui::Text("features: peripheral %d, foveal RBMF %d, foveal SFF %d", snap->accumulated[0], snap->accumulated[1],
                snap->accumulated[2]);
  }
  if (st.busy && !st.waiting_for_teacher && st.progress >= 0) {
    ImGui::ProgressBar(static_cast<float>(st.progress), {-1, 0}, (st.busy_with + "...").c_str());
  } else if (st.busy && !st.waiting_for_teacher) {
    static const char* spin = "|/-\\";
    ImGui::Text("%c %s...", spin[static_cast<int>(ImGui::GetTime() * 8) % 4], st.busy_with.c_str());
  } else if (!st.busy && st.busy_seconds > 0) {
    ImGui::TextDisabled("last step: %.2f s", st.busy_seconds);
  }
  ImGui::Separator();

  // What happened, and the prompt.
  // (A failed step shows its error alone: its message says the same.)
  if (snap && !snap->message.empty() && !st.waiting_for_teacher && snap->step != LearningStep::kFailed &&
      snap->step != LearningStep::kPaused)
    ImGui::TextWrapped("%s", snap->message.c_str());
  if (snap && snap->step == LearningStep::kFailed) ErrorBox(c.shared, "The session stopped: " + snap->error);
  if (snap && snap->step == LearningStep::kPaused) {
    // A device fault: the session waits for the device and goes on by itself when it is back.
    ErrorBox(c.shared, "Paused: " + snap->error);
    ImGui::TextWrapped(
        "Everything learned so far is kept. The session goes on by itself when the device is back (it is tried "
        "again every so often), or now:");
    const bool retry = ImGui::Button("Try again now");
    Mark(c.shared, "resume");
    if (retry) c.controller.Resume();
  }
  if (!st.error.empty()) ErrorBox(c.shared, st.error);

  if (st.waiting_for_teacher) {
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 230, 80, 255));
    ImGui::SetWindowFontScale(1.3f);
    ImGui::TextWrapped("%s", st.request.prompt.c_str());
    ImGui::SetWindowFontScale(1.0f);
    ImGui::PopStyleColor();
    if (st.person_can_move) {
      const bool moved = ImGui::Button("I moved it (Space)");
      Mark(c.shared, "moved");
      if (moved || KeyPressed(c, ' ')) c.controller.Moved();
      ImGui::SameLine();
    }
    if (st.can_move_for_teacher) {
      const bool for_me = ImGui::Button(st.person_can_move ? "Move it for me (M)" : "Replay the move (M)");
      Mark(c.shared, "move_for_me");
      if (for_me || KeyPressed(c, 'M')) c.controller.MoveForMe();
    }
    ImGui::SameLine();
    const bool cancel = ImGui::Button("Cancel (Esc)");
    Mark(c.shared, "cancel");
    if (cancel || KeyPressed(c, ImGui::GetKeyIndex(ImGuiKey_Escape))) c.controller.Cancel();
  }

  // Choosing the object.
  if (snap && snap->step == LearningStep::kHypotheses && c.Idle()) {
    ImGui::TextUnformatted("Choose the object: click it in peripheral_left, or here.");
    if (ImGui::BeginListBox("##hypotheses", {-1, 5 * ImGui::GetTextLineHeightWithSpacing()})) {
      for (const Hypothesis& h : snap->hypotheses) {
        char label[96];
        std::snprintf(label, sizeof label, "%d: %s, %zu points", h.id, SurfaceName(h.kind), h.points.size());
        const int selected = c.shared.selected_hypothesis >= 0 ? c.shared.selected_hypothesis : snap->chosen;
        if (ImGui::Selectable(label, h.id == selected)) c.shared.selected_hypothesis = h.id;
        if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) c.controller.Learn(h.id);
      }
      ImGui::EndListBox();
    }
    const int id = c.shared.selected_hypothesis >= 0 ? c.shared.selected_hypothesis : snap->chosen;
    const bool look = ImGui::Button("Look at this one (L)");
    Mark(c.shared, "look");
    if (look || KeyPressed(c, 'L')) c.controller.Learn(id);
    ImGui::SameLine();
    const bool find = ImGui::Button("It has none: find it by a move (F)");
    Mark(c.shared, "find_by_move");
    if (find || KeyPressed(c, 'F')) c.controller.FindByMotion();
  }

  // Naming.
  if (snap &&
      (snap->step == LearningStep::kDone || snap->step == LearningStep::kFailed ||
       snap->step == LearningStep::kPaused) &&
      c.Idle() && snap->validated_moves > 0) {
    if (st.unsaved) {
      ImGui::TextUnformatted("Name the object and save it:");
      ImGui::SetNextItemWidth(-90);
      bool enter = ImGui::InputText("##name", &c.shared.name, ImGuiInputTextFlags_EnterReturnsTrue);
      // (ImGui 1.86 misses an Enter pressed and released between two frames.)
      enter = enter || (ImGui::IsItemActive() && (TypedKey(ImGui::GetKeyIndex(ImGuiKey_Enter)) ||
                                                  TypedKey(ImGui::GetKeyIndex(ImGuiKey_KeyPadEnter))));
      Mark(c.shared, "name");
      ImGui::SameLine();
      const bool save = ImGui::Button("Save");
      Mark(c.shared, "save");
      if ((save || enter) && !c.shared.name.empty()) c.controller.Save(c.shared.name);
      if (st.database.empty()) ErrorBox(c.shared, "No database is open: open one in the Database tab.");
    } else if (!st.last_saved.empty()) {
      ImGui::Text("Saved as \"%s\".", st.last_saved.c_str());
    }
  }

  ImGui::Separator();
  ImGui::BeginDisabled(!c.Idle() || !st.devices_ready);
  const bool start = ImGui::Button("New session (N)");
  Mark(c.shared, "new_session");
  if (start || (c.Idle() && st.devices_ready && KeyPressed(c, 'N'))) StartSession(c);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextDisabled("%d moves per session", c.shared.parameters.pushes);
  ImGui::End();
}

}  // namespace saccade::ui
