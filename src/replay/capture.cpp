#include "replay/capture.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace rampmerge::replay {

using nlohmann::json;
using ojson = nlohmann::ordered_json;  // writes keep the order below: format and version first
using scenario::LaneGroup;
using scenario::Role;

namespace {
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
}  // namespace

bool ActionRecord::operator==(const ActionRecord& o) const {
  return slot == o.slot && same(requested_mps2, o.requested_mps2) &&
         same(applied_mps2, o.applied_mps2);
}

bool VehicleRecord::operator==(const VehicleRecord& o) const {
  return slot == o.slot && same(x_m, o.x_m) && lane == o.lane && same(speed_mps, o.speed_mps) &&
         sumo_lane == o.sumo_lane && same(lane_pos_m, o.lane_pos_m);
}

const std::vector<reward::Collision>& Capture::final_collisions() const {
  static const std::vector<reward::Collision> kNone;
  return steps.empty() ? kNone : steps.back().collisions;
}

scenario::TrafficSnapshot Capture::state_after(int step) const {
  scenario::TrafficSnapshot snap;
  snap.step = step;
  for (const VehicleRecord& r : steps.at(size_t(step)).vehicles) {
    const scenario::VehicleSpec* s = spec(r.slot);
    if (s == nullptr) continue;  // parse_capture refuses such a capture
    snap.vehicles.push_back({r.slot, s->role, r.lane, r.x_m, r.speed_mps, s->length_m});
  }
  return snap;
}

const scenario::VehicleSpec* Capture::spec(int slot) const {
  if (slot >= 0 && slot < int(scenario.vehicles.size())) return &scenario.vehicles[size_t(slot)];
  for (const StepRecord& s : steps) {
    for (const InsertRecord& i : s.inserted) {
      if (i.slot == slot) return &i.spec;
    }
  }
  return nullptr;
}

std::string fnv1a64_hex(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string network_file_hash(const std::filesystem::path& net_file) {
  return fnv1a64_hex(read_file(net_file));
}

NetworkInfo network_info(const scenario::Geometry& g) {
  NetworkInfo n;
  n.name = g.name;
  n.dir = std::filesystem::absolute(g.dir).lexically_normal().string();
  n.net_file = g.net_file.filename().string();
  n.net_hash = network_file_hash(g.net_file);
  n.merge_lanes = g.merge_lanes;
  n.traffic_lanes = g.traffic_lanes;
  n.goal_lane = g.goal_lane;
  n.goal_pos_m = g.goal_pos_m;
  n.merge_target_lane = g.merge_target_lane;
  for (const auto& r : g.route_files) {
    n.route_files.push_back(r.filename().string());
    n.route_hashes.push_back(fnv1a64_hex(read_file(r)));
  }
  return n;
}

namespace {

// Reading goes through a context that knows the file and line for messages.
class Reader {
 public:
  Reader(const std::string& file, int line) : file_(file), line_(line) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw CaptureError("capture '" + file_ + "' line " + std::to_string(line_) +
                       " is malformed: " + what);
  }

  const json& at(const json& j, const char* key) const {
    if (!j.is_object()) fail(std::string("expected an object holding '") + key + "'");
    auto it = j.find(key);
    if (it == j.end()) fail(std::string("missing '") + key + "'");
    return *it;
  }
  double num(const json& j) const {
    if (j.is_null()) return std::nan("");  // non-finite numbers are written as null
    if (!j.is_number()) fail("expected a number, got " + j.dump());
    return j.get<double>();
  }
  double num(const json& j, const char* key) const { return num(at(j, key)); }
  int64_t integer(const json& j) const {
    if (!j.is_number_integer()) fail("expected an integer, got " + j.dump());
    return j.get<int64_t>();
  }
  int64_t integer(const json& j, const char* key) const { return integer(at(j, key)); }
  uint64_t unsigned_integer(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_number_unsigned()) fail(std::string("'") + key + "' must be a non-negative integer");
    return v.get<uint64_t>();
  }
  std::string str(const json& j) const {
    if (!j.is_string()) fail("expected a string, got " + j.dump());
    return j.get<std::string>();
  }
  std::string str(const json& j, const char* key) const { return str(at(j, key)); }
  bool boolean(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_boolean()) fail(std::string("'") + key + "' must be true or false");
    return v.get<bool>();
  }
  const json& array(const json& j, size_t min_size = 0) const {
    if (!j.is_array() || j.size() < min_size)
      fail("expected an array of at least " + std::to_string(min_size) + ", got " + j.dump());
    return j;
  }
  // an optional array member: empty when absent
  const json& list(const json& j, const char* key) const {
    static const json kEmpty = json::array();
    auto it = j.find(key);
    if (it == j.end()) return kEmpty;
    return array(*it);
  }
  std::vector<std::string> strings(const json& j, const char* key) const {
    std::vector<std::string> out;
    for (const json& s : array(at(j, key))) out.push_back(str(s));
    return out;
  }

  template <class E, size_t N>
  E word(const json& j, const NameTable<E, N>& names, const char* what) const {
    const std::string s = str(j);
    if (const auto v = names.parse(s)) return *v;
    fail("unknown " + std::string(what) + " '" + s + "' (one of " + names.words() + ")");
  }

 private:
  const std::string& file_;
  int line_;
};

// ---- writing --------------------------------------------------------------------------------

// Finite numbers as the shortest text that reads back exactly; others as null.
ojson number(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

ojson range_json(const config::Range& r) { return ojson::array({number(r.lo), number(r.hi)}); }

ojson spec_json(const scenario::VehicleSpec& s) {
  return {{"role", scenario::to_string(s.role)},
          {"lane", scenario::to_string(s.lane)},
          {"x_m", number(s.x_m)},
          {"speed_mps", number(s.speed_mps)},
          {"length_m", number(s.length_m)},
          {"policy", config::to_string(s.policy)},
          {"tiv_threshold_s", number(s.tiv_threshold_s)}};
}

ojson header_json_common(const Capture& c) {
  const NetworkInfo& n = c.network;
  const scenario::Scenario& s = c.scenario;
  ojson vehicles = ojson::array();
  for (const auto& v : s.vehicles) vehicles.push_back(spec_json(v));
  ojson policies = ojson::array();
  for (auto p : s.stream.policies) policies.push_back(config::to_string(p));
  return {
      {"format", kCaptureFormat},
      {"version", c.version},
      {"name", c.name},
      {"source", c.source},
      {"rampmerge", c.rampmerge_version},
      {"sumo", c.sumo_version},
      {"network",
       {{"name", n.name},
        {"dir", n.dir},
        {"net_file", n.net_file},
        {"net_fnv1a64", n.net_hash},
        {"merge_lanes", n.merge_lanes},
        {"traffic_lanes", n.traffic_lanes},
        {"goal_lane", n.goal_lane},
        {"goal_pos_m", number(n.goal_pos_m)},
        {"merge_target_lane", n.merge_target_lane},
        {"route_files", n.route_files},
        {"route_fnv1a64", n.route_hashes}}},
      {"config_hash", c.config_hash},
      {"seeds", {{"run", c.run_seed}, {"episode", c.episode_seed}, {"sumo", c.sumo_seed}}},
      {"sumo_start_time_s", number(c.sumo_start_time_s)},
      {"limits",
       {{"dt_s", number(c.limits.dt_s)},
        {"a_min_mps2", number(c.limits.a_min_mps2)},
        {"a_max_mps2", number(c.limits.a_max_mps2)},
        {"v_max_mps", number(c.limits.v_max_mps)}}},
      {"collision_tolerance_m", number(c.collision_tolerance_m)},
      {"max_steps", c.max_steps},
      {"scenario",
       {{"kind", config::to_string(s.kind)},
        {"ramp_length_m", number(s.ramp_length_m)},
        {"differential_m", number(s.differential_m)},
        {"gap_m", number(s.gap_m)},
        {"vehicles", vehicles},
        {"stream",
         {{"regenerate", s.stream.regenerate},
          {"gap_m", number(s.stream.gap_m)},
          {"insert_x_m", number(s.stream.insert_x_m)},
          {"length_m", range_json(s.stream.length_m)},
          {"tiv_threshold_s", range_json(s.stream.tiv_threshold_s)},
          {"policies", policies}}}}},
      // what the arrays of the step lines hold, for readers of the file
      {"columns",
       {{"actions", {"slot", "requested_mps2", "applied_mps2"}},
        {"vehicles", {"slot", "x_m", "lane", "speed_mps", "sumo_lane", "lane_pos_m"}},
        {"merges", {"slot", "time_in_step_s"}},
        {"collisions", {"first_slot", "second_slot", "at_fault_slot", "kind", "overlap_m"}}}},
      {"config", c.config_toml},
  };
}

ojson header_json(const Capture& c) {
  ojson h = header_json_common(c);
  // an under-powered ego's own limits, only when it had them (other captures are unchanged)
  if (c.ego_limits) {
    h["ego_limits"] = {{"a_min_mps2", number(c.ego_limits->a_min_mps2)},
                       {"a_max_mps2", number(c.ego_limits->a_max_mps2)}};
  }
  return h;
}

ojson collision_row(const reward::Collision& k) {
  return ojson::array(
      {k.first_slot, k.second_slot, k.at_fault_slot, to_string(k.kind), number(k.overlap_m)});
}

ojson step_json(const StepRecord& s) {
  ojson j = {{"step", s.step}};
  if (s.step > 0) {
    ojson actions = ojson::array();
    for (const auto& a : s.actions)
      actions.push_back(ojson::array({a.slot, number(a.requested_mps2), number(a.applied_mps2)}));
    j["actions"] = std::move(actions);
  }
  ojson vehicles = ojson::array();
  for (const auto& v : s.vehicles) {
    vehicles.push_back(ojson::array({v.slot, number(v.x_m), scenario::to_string(v.lane),
                                     number(v.speed_mps), v.sumo_lane, number(v.lane_pos_m)}));
  }
  j["vehicles"] = std::move(vehicles);
  if (!s.inserted.empty()) {
    ojson ins = ojson::array();
    for (const auto& i : s.inserted) {
      ojson v = spec_json(i.spec);
      v["slot"] = i.slot;
      ins.push_back(std::move(v));
    }
    j["inserted"] = std::move(ins);
  }
  if (!s.merges.empty()) {
    ojson m = ojson::array();
    for (const auto& e : s.merges) m.push_back(ojson::array({e.slot, number(e.time_in_step_s)}));
    j["merges"] = std::move(m);
  }
  if (!s.collisions.empty()) {
    ojson k = ojson::array();
    for (const auto& e : s.collisions) k.push_back(collision_row(e));
    j["collisions"] = std::move(k);
  }
  return j;
}

ojson outcome_json(const Capture& c) {
  // the fault in words, for a reader of the file; the data is the last step's collisions
  auto role_of = [&](int slot) -> std::string {
    const auto* s = c.spec(slot);
    return s ? std::string(scenario::to_string(s->role)) : "?";
  };
  ojson collisions = ojson::array();
  for (const auto& k : c.final_collisions()) {
    collisions.push_back({{"slots", {k.first_slot, k.second_slot}},
                          {"roles", {role_of(k.first_slot), role_of(k.second_slot)}},
                          {"kind", to_string(k.kind)},
                          {"at_fault_slot", k.at_fault_slot},
                          {"at_fault_role", role_of(k.at_fault_slot)},
                          {"overlap_m", number(k.overlap_m)}});
  }
  return {{"outcome", reward::to_string(c.outcome)},
          {"steps", c.num_steps()},
          {"front_merged", c.front_merged},
          {"collisions", collisions}};
}

// ---- reading --------------------------------------------------------------------------------

config::Range read_range(const Reader& r, const json& j) {
  const json& a = r.array(j, 2);
  return {r.num(a[0]), r.num(a[1])};
}

scenario::VehicleSpec read_spec(const Reader& r, const json& j) {
  scenario::VehicleSpec s;
  s.role = r.word(r.at(j, "role"), scenario::kRoleNames, "role");
  s.lane = r.word(r.at(j, "lane"), scenario::kLaneGroupNames, "lane");
  s.x_m = r.num(j, "x_m");
  s.speed_mps = r.num(j, "speed_mps");
  s.length_m = r.num(j, "length_m");
  s.policy = r.word(r.at(j, "policy"), config::kTrafficPolicyNames, "policy");
  s.tiv_threshold_s = r.num(j, "tiv_threshold_s");
  return s;
}

void read_header(const Reader& r, const json& h, Capture& c) {
  c.name = r.str(h, "name");
  c.source = r.str(h, "source");
  c.rampmerge_version = r.str(h, "rampmerge");
  c.sumo_version = r.str(h, "sumo");
  const json& n = r.at(h, "network");
  c.network.name = r.str(n, "name");
  c.network.dir = r.str(n, "dir");
  c.network.net_file = r.str(n, "net_file");
  c.network.net_hash = r.str(n, "net_fnv1a64");
  c.network.merge_lanes = r.strings(n, "merge_lanes");
  c.network.traffic_lanes = r.strings(n, "traffic_lanes");
  c.network.goal_lane = r.str(n, "goal_lane");
  c.network.goal_pos_m = r.num(n, "goal_pos_m");
  c.network.merge_target_lane = r.str(n, "merge_target_lane");
  for (const json& f : r.list(n, "route_files")) c.network.route_files.push_back(r.str(f));
  for (const json& f : r.list(n, "route_fnv1a64")) c.network.route_hashes.push_back(r.str(f));
  if (c.network.route_files.size() != c.network.route_hashes.size())
    r.fail("one hash per route file");
  c.config_hash = r.str(h, "config_hash");
  c.config_toml = r.str(h, "config");
  const json& seeds = r.at(h, "seeds");
  c.run_seed = r.unsigned_integer(seeds, "run");
  c.episode_seed = r.unsigned_integer(seeds, "episode");
  c.sumo_seed = r.unsigned_integer(seeds, "sumo");
  c.sumo_start_time_s = h.contains("sumo_start_time_s") ? r.num(h, "sumo_start_time_s") : 0.0;
  const json& lim = r.at(h, "limits");
  c.limits.dt_s = r.num(lim, "dt_s");
  c.limits.a_min_mps2 = r.num(lim, "a_min_mps2");
  c.limits.a_max_mps2 = r.num(lim, "a_max_mps2");
  c.limits.v_max_mps = r.num(lim, "v_max_mps");
  if (!(c.limits.dt_s > 0.0)) r.fail("limits.dt_s must be positive");
  if (h.contains("ego_limits")) {
    // an under-powered ego: its own acceleration bounds, the rest as the scene's
    const json& e = r.at(h, "ego_limits");
    c.ego_limits = c.limits;
    c.ego_limits->a_min_mps2 = r.num(e, "a_min_mps2");
    c.ego_limits->a_max_mps2 = r.num(e, "a_max_mps2");
  }
  c.collision_tolerance_m = r.num(h, "collision_tolerance_m");
  c.max_steps = static_cast<int>(r.integer(h, "max_steps"));
  const json& s = r.at(h, "scenario");
  c.scenario.kind = r.word(r.at(s, "kind"), config::kSceneKindNames, "scene kind");
  c.scenario.ramp_length_m = r.num(s, "ramp_length_m");
  c.scenario.differential_m = r.num(s, "differential_m");
  c.scenario.gap_m = r.num(s, "gap_m");
  for (const json& v : r.array(r.at(s, "vehicles"))) c.scenario.vehicles.push_back(read_spec(r, v));
  const json& st = r.at(s, "stream");
  c.scenario.stream.regenerate = r.boolean(st, "regenerate");
  c.scenario.stream.gap_m = r.num(st, "gap_m");
  c.scenario.stream.insert_x_m = r.num(st, "insert_x_m");
  c.scenario.stream.length_m = read_range(r, r.at(st, "length_m"));
  c.scenario.stream.tiv_threshold_s = read_range(r, r.at(st, "tiv_threshold_s"));
  c.scenario.stream.policies.clear();
  for (const json& p : r.array(r.at(st, "policies")))
    c.scenario.stream.policies.push_back(r.word(p, config::kTrafficPolicyNames, "policy"));
}

StepRecord read_step(const Reader& r, const json& j) {
  StepRecord s;
  s.step = static_cast<int>(r.integer(j, "step"));
  auto slot = [&](const json& v) {
    const int64_t k = r.integer(v);
    if (k < 0 || k > 1000000) r.fail("slot " + std::to_string(k) + " is out of range");
    return static_cast<int>(k);
  };
  for (const json& a : r.list(j, "actions")) {
    const json& row = r.array(a, 3);
    s.actions.push_back({slot(row[0]), r.num(row[1]), r.num(row[2])});
  }
  for (const json& v : r.array(r.at(j, "vehicles"))) {
    const json& row = r.array(v, 6);
    s.vehicles.push_back({slot(row[0]), r.num(row[1]),
                          r.word(row[2], scenario::kLaneGroupNames, "lane"), r.num(row[3]),
                          r.str(row[4]), r.num(row[5])});
  }
  for (const json& i : r.list(j, "inserted"))
    s.inserted.push_back({slot(r.at(i, "slot")), read_spec(r, i)});
  for (const json& m : r.list(j, "merges")) {
    const json& row = r.array(m, 2);
    s.merges.push_back({slot(row[0]), r.num(row[1])});
  }
  for (const json& k : r.list(j, "collisions")) {
    const json& row = r.array(k, 5);
    reward::Collision c;
    c.first_slot = slot(row[0]);
    c.second_slot = slot(row[1]);
    c.at_fault_slot = slot(row[2]);
    c.kind = r.word(row[3], reward::kCollisionKindNames, "collision kind");
    c.overlap_m = r.num(row[4]);
    s.collisions.push_back(c);
  }
  return s;
}

// A member of the header or end record, if it is there with the type T (else T()): these lines
// are read before the file is known to be whole, so any value may sit there.
template <class T>
T field(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) return T();
  if constexpr (std::is_same_v<T, std::string>) {
    return it->is_string() ? it->get<std::string>() : T();
  } else {
    return it->is_number_unsigned() ? it->get<T>() : T();
  }
}

json parse_line(std::string_view line, const std::string& file, int number) {
  try {
    return json::parse(line);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
    throw CaptureError("capture '" + file + "' line " + std::to_string(number) +
                       " is not valid JSON: " + e.what());
  }
}

}  // namespace

std::string serialize(const Capture& c) {
  std::string out = header_json(c).dump();
  out += '\n';
  for (const StepRecord& s : c.steps) {
    out += step_json(s).dump();
    out += '\n';
  }
  out += outcome_json(c).dump();
  out += '\n';
  const size_t lines = c.steps.size() + 2;
  const ojson end = {{"end", kCaptureFormat},
                     {"lines", lines},
                     {"bytes", out.size()},
                     {"fnv1a64", fnv1a64_hex(out)}};
  out += end.dump();
  out += '\n';
  return out;
}

Capture parse_capture(std::string_view text, const std::string& file) {
  const std::string where = "capture '" + file + "'";
  if (text.empty())
    throw CaptureError(where +
                       " is empty: not a rampmerge capture, or cut off before its first line");

  // the header first: a file of another kind or version is named as such, whatever else is wrong
  const size_t eol = text.find('\n');
  if (eol == std::string_view::npos) {
    throw CaptureError(where + " is truncated: it ends after " + std::to_string(text.size()) +
                       " bytes, inside its header line");
  }
  json header;
  try {
    header = json::parse(text.substr(0, eol));
  } catch (const json::exception&) {
    throw CaptureError(where + " is not a rampmerge capture: its first line is not a JSON header");
  }
  if (!header.is_object() || field<std::string>(header, "format") != kCaptureFormat) {
    throw CaptureError(where + " is not a rampmerge capture: its header has no \"format\": \"" +
                       std::string(kCaptureFormat) + "\"");
  }
  const auto version = header.find("version");
  if (version == header.end() || !version->is_number_integer()) {
    throw CaptureError(where + " has no format version in its header");
  }
  if (version->get<int64_t>() != kCaptureVersion) {
    throw CaptureError(
        where + " has capture format version " + std::to_string(version->get<int64_t>()) +
        "; this rampmerge (" + "reads version " + std::to_string(kCaptureVersion) +
        ") cannot replay it: use the rampmerge that wrote it, or capture the episode again");
  }

  // the end line: its byte count, line count and checksum cover everything before it
  if (text.back() != '\n') {
    throw CaptureError(where + " is truncated: it ends after " + std::to_string(text.size()) +
                       " bytes in the middle of a line, without its end record");
  }
  const size_t last_start = text.rfind('\n', text.size() - 2) + 1;  // npos + 1 == 0
  const std::string_view last = text.substr(last_start, text.size() - 1 - last_start);
  json end;
  try {
    end = json::parse(last);
  } catch (const json::exception&) {
    end = nullptr;
  }
  if (!end.is_object() || field<std::string>(end, "end") != kCaptureFormat) {
    throw CaptureError(
        where + " is truncated: it ends after " + std::to_string(text.size()) +
        " bytes without its end record (the file was cut short, or its writer was stopped)");
  }
  const std::string_view body = text.substr(0, last_start);
  const auto bytes = field<uint64_t>(end, "bytes");
  const auto lines = field<uint64_t>(end, "lines");
  const size_t body_lines = static_cast<size_t>(std::count(body.begin(), body.end(), '\n'));
  if (bytes != body.size() || lines != body_lines) {
    throw CaptureError(where + " is damaged: its end record says " + std::to_string(bytes) +
                       " bytes in " + std::to_string(lines) + " lines, but " +
                       std::to_string(body.size()) + " bytes in " + std::to_string(body_lines) +
                       " lines precede it");
  }
  if (field<std::string>(end, "fnv1a64") != fnv1a64_hex(body)) {
    throw CaptureError(where + " is corrupted: its checksum does not match its contents (fnv1a64 " +
                       fnv1a64_hex(body) + ", the end record says " +
                       (field<std::string>(end, "fnv1a64").empty()
                            ? std::string("none")
                            : field<std::string>(end, "fnv1a64")) +
                       ")");
  }
  if (body_lines < 3) throw CaptureError(where + " is malformed: it holds no steps");

  // header, steps, outcome
  Capture c;
  c.version = kCaptureVersion;
  read_header(Reader(file, 1), header, c);
  size_t pos = eol + 1;
  int line_no = 1;
  std::vector<json> rest;
  while (pos < body.size()) {
    const size_t e = body.find('\n', pos);
    rest.push_back(parse_line(body.substr(pos, e - pos), file, ++line_no));
    pos = e + 1;
  }
  for (size_t i = 0; i + 1 < rest.size(); ++i) {
    const Reader r(file, int(i) + 2);
    StepRecord s = read_step(r, rest[i]);
    if (s.step != int(i))
      r.fail("expected step " + std::to_string(i) + ", found step " + std::to_string(s.step));
    c.steps.push_back(std::move(s));
  }
  const Reader r(file, int(rest.size()) + 1);
  const json& o = rest.back();
  c.outcome = r.word(r.at(o, "outcome"), reward::kOutcomeNames, "outcome");
  c.front_merged = r.boolean(o, "front_merged");
  if (r.integer(o, "steps") != c.num_steps())
    r.fail("the outcome line counts a different number of steps");
  return c;
}

void save_capture(const std::filesystem::path& file, const Capture& capture) {
  write_file_atomic(file, serialize(capture));
}

Capture load_capture(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw CaptureError("capture '" + file.string() + "' does not exist");
  }
  return parse_capture(read_file(file), file.string());
}

}  // namespace rampmerge::replay
