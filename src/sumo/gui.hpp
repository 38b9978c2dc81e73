#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_set>
#include <vector>

#include "sumo/session.hpp"

namespace rampmerge::sumo {

// An RGBA colour for vehicles and highlights.
struct Color {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
  uint8_t a = 255;

  bool operator==(const Color&) const = default;
};

// Whether this build's libsumo can run sumo-gui in-process (SUMO::libsumocpp with HAVE_LIBSUMOGUI).
bool gui_available();

// Vehicle colours, the view and screenshots of a sumo-gui session (SessionOptions::gui). These
// are the project's only GUI-only libsumo calls; like every libsumo call they live in sumo/.
//
// Observed on SUMO 1.15 (SUMO_NOTES "GUI and replay"): a screenshot asked for before a step is
// written when that step completes, and shows the state after it.
class GuiView {
 public:
  // Throws: SumoError if the session is not a sumo-gui session or has no view `view_id`.
  explicit GuiView(SumoSession& session, std::string view_id = "View #0");

  GuiView(const GuiView&) = delete;
  GuiView& operator=(const GuiView&) = delete;

  // Colours a vehicle. Throws: SumoError if SUMO does not know it.
  void set_color(const std::string& vehicle_id, Color color);

  // Draws a ring of `color` around a vehicle for the rest of the run (collisions).
  void highlight(const std::string& vehicle_id, Color color);

  // Keeps the view centred on a vehicle (empty id: stop tracking).
  void track(const std::string& vehicle_id);

  // Sets the zoom in percent (100: the whole network fits the window).
  void set_zoom(double percent);

  // Draws a line of `color`, `width_m` wide, across two or more lanes side by side (of one
  // edge) at `pos_m` along them, reaching half a lane width beyond the outer two: the goal line.
  // Throws: SumoError if fewer than two lanes are given, SUMO does not know one, or refuses the
  // polygon.
  void draw_line_across(const std::string& id, const std::vector<std::string>& lanes, double pos_m,
                        Color color, double width_m);

  // A text label in the view, `offset_m` beside a vehicle (the offset in the network's x, y), made
  // on the first call and moved and rewritten on each later one. Throws: SumoError.
  void label_beside(const std::string& label_id, const std::string& vehicle_id, double dx_m,
                    double dy_m, const std::string& text, Color color);

  // Asks for a PNG of the view, width x height pixels (-1: the window size). SUMO writes it when
  // the next step completes, showing the state after that step.
  void screenshot(const std::filesystem::path& file, int width, int height);

  const std::string& view_id() const { return view_; }

 private:
  SumoSession& session_;
  std::string view_;
  std::unordered_set<std::string> labels_;  // POIs made by label_beside
};

}  // namespace rampmerge::sumo
