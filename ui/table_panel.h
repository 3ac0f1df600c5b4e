#pragma once
// The table from above, for a person who arranges it by hand (the simulated head): the table
// top, the objects' footprints, what each camera sees of the table, where the head looks. Drag an
// object to slide it (it stops at another object and at the table's edge), turn the wheel while
// dragging to turn it; then "I moved it" as with a real head. Beside it: put an object on the
// table, take one away, what the simulated teacher would have refused of the last move, and what
// the left peripheral camera sees after it.

#include <string>

#include "ui/panel.h"

namespace saccade::ui {

class TablePanel {
 public:
  void Draw(PanelContext& c);

 private:
  void DrawView(PanelContext& c, const TableLayout& table, bool can_arrange);
  void DrawSide(PanelContext& c, const TableLayout& table, bool can_arrange);
  std::string selected_;                                   ///< the object the side panel acts on
  std::string dragged_;                                    ///< the object under the hand, while the button is held
  Eigen::Vector2d grab_offset_ = Eigen::Vector2d::Zero();  ///< the object's centre from the pointer
  double drag_yaw_ = 0;
  bool slid_ = false;  ///< the dragged object was slid since it was picked up
  Eigen::Vector2d last_sent_ = Eigen::Vector2d::Constant(1e9);
  double last_sent_yaw_ = 1e9;
  int addable_ = 0;  ///< index into TableLayout::addable
  Texture view_;     ///< the last hand move's left peripheral view
  const void* shown_view_ = nullptr;
};

}  // namespace saccade::ui
