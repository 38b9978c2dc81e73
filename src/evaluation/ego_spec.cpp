#include "evaluation/ego_spec.hpp"

#include "core/error.hpp"

namespace rampmerge::evaluation {

namespace {
constexpr std::string_view kPrefix = "checkpoint:";
constexpr const char* kForms =
    "expected constant, accel, brake, random, ideal, cell_plan, replan or checkpoint:PATH";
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
  for (const auto& [text, kind] :
       {std::pair{"ideal", Kind::kIdeal}, std::pair{"cell_plan", Kind::kCellPlan},
        std::pair{"replan", Kind::kReplan}}) {
    if (spec == text) {
      e.kind = kind;
      e.name = text;
      return e;
    }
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
