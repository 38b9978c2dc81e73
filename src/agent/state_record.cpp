#include "agent/state_record.hpp"

#include <string>

namespace rampmerge::agent {

namespace {

constexpr uint32_t kStateFormat = 1;

}  // namespace

void write_state_record(CheckpointFile& file, config::PreviousAction included) {
  if (included == config::PreviousAction::kNone) return;
  BinaryWriter w;
  w.write_u32(kStateFormat);
  w.write_string(config::to_string(included));
  file.add_section(std::string(kStateSection), std::move(w));
}

config::PreviousAction read_state_record(const CheckpointFile& file) {
  if (!file.has_section(kStateSection)) return config::PreviousAction::kNone;
  BinaryReader r = file.section(kStateSection);
  if (r.read_u32("observation section format") != kStateFormat)
    r.fail("unknown observation section format");
  const std::string name = r.read_string("include_previous_action");
  const auto included = config::kPreviousActionNames.parse(name);
  if (!included) {
    r.fail("include_previous_action '" + name.substr(0, 40) + "' is not one of " +
           config::kPreviousActionNames.words());
  }
  r.expect_end();
  return *included;
}

}  // namespace rampmerge::agent
