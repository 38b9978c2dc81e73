#pragma once

#include <string_view>

#include "agent/checkpoint.hpp"
#include "config/config.hpp"

namespace rampmerge::agent {

// What a trainer's checkpoint records of its networks' states beyond their sizes: which of them
// end in the vehicle's previous action (observation.include_previous_action; docs/model.md §5,
// "Variants"). A state size alone does not tell: a three-vehicle merge state with the previous
// action has the full scene's 7 inputs. The section is written only when a network takes the
// previous action, so a checkpoint without it (every default one, and every earlier one) holds
// the paper's Table-1 states.
inline constexpr std::string_view kStateSection = "observation";

// Adds the section to `file` unless `included` is none.
void write_state_record(CheckpointFile& file, config::PreviousAction included);

// Which networks of `file` take the previous action (none without the section).
// Throws: CheckpointError naming the file if the section is malformed.
config::PreviousAction read_state_record(const CheckpointFile& file);

}  // namespace rampmerge::agent
