#include "evaluation/ego_spec.hpp"

#include "core/error.hpp"

namespace rampmerge::evaluation {

namespace {
constexpr std::string_view kPrefix = "checkpoint:";
constexpr const char* kForms =
    "expected constant, accel, brake, random, ideal, cell_plan or checkpoint:PATH";
}  // namespace

std::string EgoSpec::text() const {
  if (kind == Kind::kCheckpoint) return std::string(kPrefix) + checkpoint.string();
  return name;
}

EgoSpec EgoSpec::parse(std::string_view spec) {
  EgoSpec e;
  if (spec == "constant" || spec == "accel" || spec == "brake" || spec == "random") {
    e.kind = Kind::kFixed;
    e.name = std::string(spec);
    return e;
  }
  if (spec == "ideal" || spec == "cell_plan") {
    e.kind = spec == "ideal" ? Kind::kIdeal : Kind::kCellPlan;
    e.name = std::string(spec);
    return e;
  }
  if (spec.substr(0, kPrefix.size()) == kPrefix) {
    const std::string_view path = spec.substr(kPrefix.size());
    if (path.empty())
      throw ConfigError("--ego 'checkpoint:' names no file (expected checkpoint:PATH)");
    e.kind = Kind::kCheckpoint;
    e.name = "checkpoint";
    e.checkpoint = std::filesystem::path(std::string(path));
    return e;
  }
  throw ConfigError("unknown ego '" + std::string(spec) + "' (" + kForms + ")");
}

}  // namespace rampmerge::evaluation
