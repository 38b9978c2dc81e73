#include "sumo/gui.hpp"

#include <algorithm>

#include "sumo/guard.hpp"

namespace rampmerge::sumo {

using detail::guarded;

bool gui_available() {
#ifdef HAVE_LIBSUMOGUI
  return true;
#else
  return false;
#endif
}

GuiView::GuiView(SumoSession& session, std::string view_id)
    : session_(session), view_(std::move(view_id)) {
  if (!session_.options().gui) {
    throw SumoError("sumo-gui view '" + view_ +
                    "' asked for, but SUMO was started without the GUI");
  }
#ifdef HAVE_LIBSUMOGUI
  const auto views = guarded("GUI::getIDList", "", [] { return libsumo::GUI::getIDList(); });
  if (std::find(views.begin(), views.end(), view_) == views.end()) {
    std::string known;
    for (const auto& v : views) known += (known.empty() ? "'" : ", '") + v + "'";
    throw SumoError("sumo-gui has no view '" + view_ +
                    "' (views: " + (known.empty() ? "none" : known) + ")");
  }
#else
  throw SumoError("this build's libsumo has no GUI support (HAVE_LIBSUMOGUI is not defined)");
#endif
}

void GuiView::set_color(const std::string& vehicle_id, Color c) {
  guarded("Vehicle::setColor", vehicle_id,
          [&] { libsumo::Vehicle::setColor(vehicle_id, libsumo::TraCIColor(c.r, c.g, c.b, c.a)); });
}

void GuiView::highlight(const std::string& vehicle_id, Color c) {
  // size -1: SUMO picks a ring just around the vehicle; duration -1: until the vehicle leaves
  guarded("Vehicle::highlight", vehicle_id, [&] {
    libsumo::Vehicle::highlight(vehicle_id, libsumo::TraCIColor(c.r, c.g, c.b, c.a), -1, -1, -1, 0);
  });
}

#ifdef HAVE_LIBSUMOGUI
void GuiView::track(const std::string& vehicle_id) {
  guarded("GUI::trackVehicle", vehicle_id, [&] { libsumo::GUI::trackVehicle(view_, vehicle_id); });
}

void GuiView::set_zoom(double percent) {
  guarded("GUI::setZoom", "", [&] { libsumo::GUI::setZoom(view_, percent); });
}

void GuiView::screenshot(const std::filesystem::path& file, int width, int height) {
  guarded("GUI::screenshot", "",
          [&] { libsumo::GUI::screenshot(view_, file.string(), width, height); });
}
#else
void GuiView::track(const std::string&) {}
void GuiView::set_zoom(double) {}
void GuiView::screenshot(const std::filesystem::path&, int, int) {}
#endif

}  // namespace rampmerge::sumo
