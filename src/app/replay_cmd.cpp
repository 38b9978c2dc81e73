// rampmerge replay: replays captured episodes through SUMO, headless or in sumo-gui.
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <thread>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "replay/capture.hpp"
#include "replay/fcd_writer.hpp"
#include "replay/replayer.hpp"
#include "replay/video.hpp"
#include "safety/rss.hpp"
#include "sumo/gui.hpp"

namespace rampmerge::app {

namespace {

namespace fs = std::filesystem;
using scenario::Role;

// Exit status of a replay that ran but does not reproduce its capture.
constexpr int kDeviates = 4;
// Set in the environment of the re-exec under xvfb-run, so it cannot loop.
constexpr const char* kUnderXvfb = "RAMPMERGE_REPLAY_UNDER_XVFB";

struct ReplayArgs {
  std::vector<std::string> files;
  bool gui = false;
  std::string frames;
  std::string frame_size = "1280x720";
  std::string video;
  int delay_ms = 0;
  double hold_s = 0.0;
  double zoom = 2000.0;
  std::string network;
  bool fcd = false;
  bool json = false;
};

// Role colours (README "Captures and replay" lists them).
sumo::Color role_color(const scenario::VehicleSpec& s) {
  switch (s.role) {
    case Role::kEgo: return {220, 30, 30};
    case Role::kFrontMerge: return {255, 150, 0};
    case Role::kTraffic: break;
  }
  switch (s.policy) {
    case config::TrafficPolicy::kConstant: return {40, 100, 235};
    case config::TrafficPolicy::kRandom: return {40, 170, 60};
    case config::TrafficPolicy::kReactive: return {150, 60, 200};
    case config::TrafficPolicy::kSumo: return {200, 120, 30};
  }
  return {128, 128, 128};
}

// What a replay view draws beside the role colours (README "Captures and replay" lists them).
constexpr sumo::Color kGoalLineColor{0, 230, 230};      // the goal line, across both lanes
constexpr sumo::Color kRssViolationColor{255, 0, 255};  // a merged vehicle violating RSS
constexpr sumo::Color kLabelColor{0, 0, 0, 0};  // the label's POI itself is not drawn, its text is

// The sumo-gui side of a replay: colours by role (or RSS violation), the goal line, a label of
// time, step and outcome, the view on the ego, frames, delay.
class GuiHooks final : public replay::ReplayHooks {
 public:
  GuiHooks(const ReplayArgs& a, fs::path frames_dir, int width, int height)
      : a_(a), frames_(std::move(frames_dir)), w_(width), h_(height) {}

  void on_start(sumo::Bridge& bridge, const replay::Capture& c) override {
    capture_ = &c;
    view_ = std::make_unique<sumo::GuiView>(bridge.session());
    const scenario::Geometry& g = bridge.geometry();
    view_->draw_line_across("rampmerge.goal", {g.goal_lane, g.merge_target_lane}, g.goal_pos_m,
                            kGoalLineColor, 0.8);
    paint_step(bridge, 0);
    label(bridge, 0);
    view_->set_zoom(a_.zoom);
    view_->track(bridge.vehicle_id(0));
  }

  void before_step(sumo::Bridge& bridge, int step) override {
    // ring the vehicles that collide in this step, so that the frame showing it shows them
    for (const auto& k : capture_->steps[size_t(step)].collisions) {
      for (int slot : {k.first_slot, k.second_slot}) {
        if (bridge.present(slot)) view_->highlight(bridge.vehicle_id(slot), {255, 200, 0});
      }
    }
    // the frame shows the state after this step: colour and label it from the capture's record
    // of that state (the replay checks that it is the replayed one)
    paint_step(bridge, step);
    label(bridge, step);
    // the screenshot asked for now is written when this step completes and shows its result
    if (!frames_.empty()) view_->screenshot(replay::frame_path(frames_, step), w_, h_);
    if (a_.delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(a_.delay_ms));
  }

  void after_step(sumo::Bridge& bridge, const replay::StepRecord& rec,
                  const scenario::TrafficSnapshot&, const reward::StepEvents&) override {
    for (const auto& ins : rec.inserted) paint(bridge, ins.slot, false);
  }

 private:
  void paint(sumo::Bridge& bridge, int slot, bool violates) {
    const auto* spec = capture_->spec(slot);
    if (spec && bridge.present(slot))
      view_->set_color(bridge.vehicle_id(slot), violates ? kRssViolationColor : role_color(*spec));
  }

  // Colours every vehicle of the capture's state after `step`: a merge vehicle in the traffic
  // lane in RSS violation (docs/model.md §8, Safety; the default parameters) in the violation
  // colour, the others by role.
  void paint_step(sumo::Bridge& bridge, int step) {
    const scenario::TrafficSnapshot snap = capture_->state_after(step);
    for (const auto& v : snap.vehicles) {
      const bool violates = scenario::is_merge(v.role) && v.lane == scenario::LaneGroup::kTraffic &&
                            safety::check_in_traffic_lane(snap, v, safety::RssParams{}).violated();
      paint(bridge, v.slot, violates);
    }
  }

  // "t = 3.20 s  step 32/57  running", over the ego; the last frame says how it ended.
  void label(sumo::Bridge& bridge, int step) {
    if (!bridge.present(0)) return;
    const bool last = step == capture_->num_steps();
    const std::string text =
        "t = " + fmt::format("{:.2f}", step * capture_->limits.dt_s) + " s   step " +
        std::to_string(step) + "/" + std::to_string(capture_->num_steps()) + "   " +
        (last ? std::string(reward::to_string(capture_->outcome)) : std::string("running"));
    view_->label_beside("rampmerge.status", bridge.vehicle_id(0), 0.0, 12.0, text, kLabelColor);
  }

  const ReplayArgs& a_;
  fs::path frames_;
  int w_, h_;
  const replay::Capture* capture_ = nullptr;
  std::unique_ptr<sumo::GuiView> view_;
};

std::string role_word(const replay::Capture& c, int slot) {
  const auto* s = c.spec(slot);
  if (s == nullptr) return "?";
  switch (s->role) {
    case Role::kEgo: return "ego";
    case Role::kFrontMerge: return "front merge";
    case Role::kTraffic: return std::string(config::to_string(s->policy)) + " traffic";
  }
  return "?";
}

// "collision: merge_point, slot 0 (ego) at fault, with slot 2 (constant traffic)"
std::string outcome_words(const replay::Capture& c) {
  std::string s(reward::to_string(c.outcome));
  for (const auto& k : c.final_collisions()) {
    const int other = k.at_fault_slot == k.first_slot ? k.second_slot : k.first_slot;
    s += "; " + std::string(reward::to_string(k.kind)) + " collision: slot " +
         std::to_string(k.at_fault_slot) + " (" + role_word(c, k.at_fault_slot) +
         ") at fault, with slot " + std::to_string(other) + " (" + role_word(c, other) + ")";
  }
  return s;
}

// The sumo-gui view: vehicles as true-size boxes, their SUMO ids (e<episode>.<slot>) beside them.
constexpr const char* kGuiSettings = R"(<viewsettings>
    <scheme name="rampmerge">
        <vehicles vehicleQuality="1" vehicle_minSize="1" vehicle_exaggeration="1"
                  vehicleName_show="1" vehicleName_size="60" vehicleName_color="0,0,0"/>
        <pois poiType_show="1" poiType_size="60" poiType_color="0,0,0" poiName_show="0"/>
    </scheme>
</viewsettings>
)";

// Replays one capture file and prints its line. Returns 0, kDeviates, or throws.
int replay_one(const ReplayArgs& a, const std::string& file, GuiHooks* hooks,
               const fs::path& frames_dir, const fs::path& gui_settings = {}) {
  const replay::Capture c = replay::load_capture(file);
  replay::SumoReplayOptions o;
  o.network_dir = a.network;
  o.gui = hooks != nullptr;
  o.gui_settings = gui_settings;
  if (a.fcd) o.fcd_output = replay::fcd_path_for(file);
  if (!frames_dir.empty()) replay::clear_frames(frames_dir);
  const replay::ReplayReport r = replay::replay_in_sumo(c, file, o, hooks);

  int frames = 0;
  if (!frames_dir.empty()) {
    // sumo-gui writes each frame as the step that shows it ends; allow the file system a moment
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    for (int k = 1; k <= r.steps; ++k) {
      const fs::path f = replay::frame_path(frames_dir, k);
      while (!replay::png_complete(f) && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      frames += replay::png_complete(f) ? 1 : 0;
    }
    if (frames != r.steps) {
      throw IoError("sumo-gui wrote " + std::to_string(frames) + " of " + std::to_string(r.steps) +
                    " whole frames into '" + frames_dir.string() + "'");
    }
  }
  if (!a.video.empty()) replay::assemble_video(frames_dir, r.steps, 1.0 / c.limits.dt_s, a.video);

  const bool ok = r.matches();
  if (!ok) {
    spdlog::warn(
        "{}: the replay deviates from the capture (largest position deviation {} m, {} other "
        "differences)",
        file, format::brief(r.max_position_error_m), r.mismatch_count);
  }
  if (a.json) {
    nlohmann::json j = {
        {"file", file},
        {"name", c.name},
        {"source", c.source},
        {"scene", config::to_string(c.scenario.kind)},
        {"network", c.network.name},
        {"steps", r.steps},
        {"outcome", reward::to_string(c.outcome)},
        {"replay_outcome", reward::to_string(r.outcome)},
        {"max_position_error_m", r.max_position_error_m},
        {"worst_step", r.worst_step},
        {"worst_slot", r.worst_slot},
        {"max_speed_error_mps", r.max_speed_error_mps},
        {"tolerance_m", replay::kReplayTolerance_m},
        {"mismatch_count", r.mismatch_count},
        {"mismatches", r.mismatches},
        {"matches", ok},
        {"fcd", a.fcd ? nlohmann::json(o.fcd_output.string()) : nlohmann::json(nullptr)},
        {"frames", frames},
        {"video", a.video.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.video)},
    };
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("%s: %s on '%s', %d steps, %s\n", file.c_str(),
                std::string(config::to_string(c.scenario.kind)).c_str(), c.network.name.c_str(),
                r.steps, outcome_words(c).c_str());
    std::string where;
    if (r.worst_step >= 0 && r.max_position_error_m > 0.0) {
      where = " at step " + std::to_string(r.worst_step) + ", slot " + std::to_string(r.worst_slot);
    }
    std::printf("  largest position deviation %s m%s (tolerance %s m): %s\n",
                format::brief(r.max_position_error_m).c_str(), where.c_str(),
                format::brief(replay::kReplayTolerance_m).c_str(),
                ok ? "the replay matches the capture" : "THE REPLAY DEVIATES FROM THE CAPTURE");
    for (const auto& m : r.mismatches) std::printf("  %s\n", m.c_str());
    if (r.mismatch_count > int(r.mismatches.size())) {
      std::printf("  ... and %d more differences\n", r.mismatch_count - int(r.mismatches.size()));
    }
    if (a.fcd) std::printf("  SUMO FCD: %s\n", o.fcd_output.c_str());
    if (frames > 0)
      std::printf("  frames: %s/frame_000001.png ... frame_%06d.png\n", frames_dir.c_str(), frames);
    if (!a.video.empty()) std::printf("  video: %s\n", a.video.c_str());
    std::fflush(stdout);
  }
  return ok ? 0 : kDeviates;
}

std::pair<int, int> parse_size(const std::string& s) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 16 || h < 16 || w > 7680 || h > 4320) {
    throw ConfigError("--frame-size '" + s +
                      "' must be WIDTHxHEIGHT in pixels, e.g. 1280x720 (16 to 7680 x 4320)");
  }
  return {w, h};
}

// This process's command line, as /proc/self/cmdline holds it.
std::vector<std::string> own_command_line() {
  const std::string raw = read_file("/proc/self/cmdline");
  std::vector<std::string> args;
  size_t start = 0;
  while (start < raw.size()) {
    const size_t end = raw.find('\0', start);
    args.push_back(raw.substr(start, end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return args;
}

// Without a display, runs this same command again under xvfb-run (it does not return then).
void reexec_under_xvfb(int width, int height) {
  if (std::getenv(kUnderXvfb) != nullptr) {
    throw IoError("sumo-gui has no display even under xvfb-run (DISPLAY is still unset)");
  }
  const auto xvfb_run = replay::find_program("xvfb-run");
  if (!xvfb_run) {
    throw IoError(
        "--frames and --video need a display: DISPLAY is unset and xvfb-run is not installed "
        "(Debian package xvfb; tools/install.sh installs it)");
  }
  std::vector<std::string> args = own_command_line();
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (args.empty() || ec)
    throw IoError("cannot re-run rampmerge under xvfb-run: /proc/self is not readable");
  args[0] = self.string();
  char screen[64];
  std::snprintf(screen, sizeof screen, "-screen 0 %dx%dx24", std::max(width, 1280),
                std::max(height, 720));
  std::vector<std::string> cmd = {xvfb_run->string(), "-a", "-s", screen};
  cmd.insert(cmd.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : cmd) argv.push_back(s.data());
  argv.push_back(nullptr);
  spdlog::info("replay: no display (DISPLAY is unset), running sumo-gui under xvfb-run");
  ::setenv(kUnderXvfb, "1", 1);
  std::fflush(nullptr);
  ::execv(xvfb_run->c_str(), argv.data());
  throw IoError("cannot run '" + xvfb_run->string() + "': " + std::strerror(errno));
}

// Headless: every file (or every path on stdin for "-"), each in a fresh SUMO.
int run_headless(const ReplayArgs& a) {
  int status = 0;
  auto one = [&](const std::string& file) {
    try {
      const int rc = replay_one(a, file, nullptr, {});
      if (rc != 0 && status == 0) status = rc;
    } catch (const Error& e) {
      spdlog::error("{}", e.what());
      status = 1;
    }
  };
  for (const std::string& f : a.files) {
    if (f != "-") {
      one(f);
      continue;
    }
    std::string line;
    while (std::getline(std::cin, line)) {
      if (!line.empty()) one(line);
    }
  }
  return status;
}

// sumo-gui: one file. The GUI session stays open (replay_in_sumo), so this ends the process with
// _Exit once every file is written and every line printed.
[[noreturn]] void run_gui(const ReplayArgs& a, int width, int height) {
  // --video alone: frames go to a temp folder beside the video
  fs::path frames_dir = a.frames;
  fs::path temp_frames;
  if (frames_dir.empty() && !a.video.empty()) {
    const fs::path v = a.video;
    temp_frames = (v.has_parent_path() ? v.parent_path() : fs::path(".")) /
                  ("." + v.filename().string() + ".frames" + std::to_string(::getpid()));
    frames_dir = temp_frames;
  }
  if (!frames_dir.empty()) fs::create_directories(frames_dir);
  const fs::path settings =
      fs::temp_directory_path() / ("rampmerge_gui_" + std::to_string(::getpid()) + ".xml");
  write_file_atomic(settings, kGuiSettings);
  auto clean = [&] {
    std::error_code ec;
    if (!temp_frames.empty()) fs::remove_all(temp_frames, ec);
    fs::remove(settings, ec);
  };
  GuiHooks hooks(a, frames_dir, width, height);
  int rc = 1;
  try {
    rc = replay_one(a, a.files.front(), &hooks, frames_dir, settings);
    // the window stays live meanwhile: sumo-gui's event loop runs in its own thread
    if (a.hold_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(a.hold_s));
  } catch (const Error& e) {
    spdlog::critical("{}", e.what());
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    rc = 3;
  }
  clean();
  std::fflush(nullptr);
  spdlog::default_logger()->flush();
  std::_Exit(rc);
}

int run_replay(const ReplayArgs& a) {
  const bool frames = !a.frames.empty() || !a.video.empty();
  const bool gui = a.gui || frames;
  const auto [width, height] = parse_size(a.frame_size);
  if (gui && (a.files.size() != 1 || a.files.front() == "-")) {
    throw UsageError("--gui, --frames and --video replay one capture file at a time");
  }
  if (gui && a.fcd)
    throw UsageError("--fcd replays headless; run it without --gui, --frames and --video");
  if (!a.video.empty()) {
    if (!replay::video_extension_supported(a.video)) {
      throw UsageError("--video '" + a.video + "': use .mp4, .mkv, .mov, .webm or .gif");
    }
    if (!replay::find_program("ffmpeg")) {
      throw IoError(
          "--video '" + a.video +
          "' needs ffmpeg, which is not installed (Debian package ffmpeg; "
          "tools/install.sh --with-bench installs it); --frames DIR alone writes the PNGs");
    }
  }
  if (!gui) return run_headless(a);

  // check the capture before any display or GUI is started
  const replay::Capture c = replay::load_capture(a.files.front());
  replay::resolve_network(c, a.files.front(), a.network);
  if (!sumo::gui_available()) throw SumoError("this build's libsumo has no sumo-gui support");
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    if (!frames) {
      throw IoError(
          "--gui needs a display, and DISPLAY is unset; to record the view without one, use "
          "--frames DIR (or --video FILE), which run sumo-gui under Xvfb");
    }
    reexec_under_xvfb(width, height);
  }
  run_gui(a, width, height);
}

}  // namespace

void add_replay(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Replay captured episodes through SUMO, check every position against the capture "
      "(exit 0: it matches; 4: it deviates by more than 1e-6 m or differs; 1: an error)");
  cmd->add_option("FILE", a->files,
                  "Capture file(s) (.capture); '-' reads capture paths from stdin, one a line")
      ->required();
  cmd->add_flag("--gui", a->gui,
                "Show the replay in sumo-gui (needs a display); vehicles coloured by role");
  cmd->add_option(
         "--frames", a->frames,
         "Write one PNG per step into DIR (frame_000001.png: after step 1) through sumo-gui; "
         "without a display it runs itself under xvfb-run")
      ->type_name("DIR");
  cmd->add_option("--frame-size", a->frame_size, "Frame size in pixels")
      ->check(parses_with([](const std::string& s) { (void)parse_size(s); }, "SIZE"))
      ->type_name("WxH")
      ->capture_default_str();
  cmd->add_option(
         "--video", a->video,
         "Assemble the frames into FILE (.mp4, .mkv, .mov, .webm, .gif) with ffmpeg, at real time")
      ->type_name("FILE");
  cmd->add_option("--delay", a->delay_ms, "Wait MS milliseconds per step in sumo-gui")
      ->type_name("MS")
      ->check(CLI::Range(0, 60000));
  cmd->add_option("--hold", a->hold_s,
                  "Keep the sumo-gui window open S seconds after the last step")
      ->type_name("S")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--zoom", a->zoom,
                  "sumo-gui zoom in percent (100: whole network), view following the ego")
      ->type_name("PERCENT")
      ->check(finite_number())
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--network", a->network,
                  "Network folder to replay on (default: the one recorded in the capture)")
      ->type_name("DIR")
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--fcd", a->fcd,
                "Also write SUMO's FCD of the replay beside each capture (<stem>.fcd.xml; FCD time "
                "t holds the "
                "state after step t/dt)");
  cmd->add_flag("--json", a->json, "Print one JSON object per capture on stdout");
  cmd->callback([&run, a] { run = [a] { return run_replay(*a); }; });
}

}  // namespace rampmerge::app
