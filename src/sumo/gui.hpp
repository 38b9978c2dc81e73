#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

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

  // Asks for a PNG of the view, width x height pixels (-1: the window size). SUMO writes it when
  // the next step completes, showing the state after that step.
  void screenshot(const std::filesystem::path& file, int width, int height);

  const std::string& view_id() const { return view_; }

 private:
  SumoSession& session_;
  std::string view_;
};

}  // namespace rampmerge::sumo
