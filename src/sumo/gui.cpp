#include "sumo/gui.hpp"

#include <algorithm>
#include <cmath>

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

void GuiView::draw_line_across(const std::string& id, const std::vector<std::string>& lanes,
                               double pos_m, Color c, double width_m) {
  if (lanes.size() < 2) throw SumoError("draw_line_across '" + id + "': needs two lanes or more");
  // the lanes' points at pos_m, in the order given; the line runs through them and half a lane
  // width beyond the first and the last
  std::vector<libsumo::TraCIPosition> points;
  double half_width = 0.0;
  for (const std::string& lane : lanes) {
    const std::string edge =
        guarded("Lane::getEdgeID", "", [&] { return libsumo::Lane::getEdgeID(lane); });
    const size_t cut = lane.rfind('_');
    int index = 0;
    try {
      index = cut == std::string::npos ? -1 : std::stoi(lane.substr(cut + 1));
    } catch (const std::exception&) {
      index = -1;
    }
    if (index < 0) throw SumoError("draw_line_across: lane id '" + lane + "' has no lane index");
    half_width = std::max(half_width, guarded("Lane::getWidth", "", [&] {
                                        return libsumo::Lane::getWidth(lane);
                                      }) / 2.0);
    points.push_back(guarded("Simulation::convert2D", "",
                             [&] { return libsumo::Simulation::convert2D(edge, pos_m, index); }));
  }
  const libsumo::TraCIPosition a = points.front(), b = points.back();
  double dx = b.x - a.x, dy = b.y - a.y;
  const double n = std::hypot(dx, dy);
  if (n < 1e-9) throw SumoError("draw_line_across '" + id + "': its lanes lie on each other");
  dx /= n;
  dy /= n;
  libsumo::TraCIPositionVector shape;
  libsumo::TraCIPosition from = a, to = b;
  from.x -= dx * half_width;
  from.y -= dy * half_width;
  to.x += dx * half_width;
  to.y += dy * half_width;
  shape.value = {from, to};
  // layer 100: above the road and below nothing that matters; vehicles are drawn on top anyway
  guarded("Polygon::add", "", [&] {
    libsumo::Polygon::add(id, shape, libsumo::TraCIColor(c.r, c.g, c.b, c.a), false, "goal line",
                          100, width_m);
  });
}

void GuiView::label_beside(const std::string& label_id, const std::string& vehicle_id, double dx_m,
                           double dy_m, const std::string& text, Color c) {
  const auto at = guarded("Vehicle::getPosition", vehicle_id,
                          [&] { return libsumo::Vehicle::getPosition(vehicle_id); });
  if (labels_.insert(label_id).second) {
    guarded("POI::add", "", [&] {
      libsumo::POI::add(label_id, at.x + dx_m, at.y + dy_m, libsumo::TraCIColor(c.r, c.g, c.b, c.a),
                        text, 200);
    });
    return;
  }
  guarded("POI::setPosition", "",
          [&] { libsumo::POI::setPosition(label_id, at.x + dx_m, at.y + dy_m); });
  guarded("POI::setType", "", [&] { libsumo::POI::setType(label_id, text); });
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
