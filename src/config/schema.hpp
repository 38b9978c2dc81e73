#pragma once

#include <string>
#include <vector>

#include "config/config.hpp"

namespace rampmerge::config {

// Where a key's default comes from, as docs/model.md marks it.
enum class Origin { kPaper, kDefault };

// One documented key of the config schema.
struct KeyDoc {
  std::string key;   // dotted: "scene.dt_s"
  std::string type;  // "number", "integer", "[lo, hi]", "list of numbers", ...
  std::string default_value;
  std::string unit;
  std::string allowed;  // range or choices
  Origin origin;
  std::string description;
};

// Every key of the config file, in file order, with its default, unit, range and origin.
// README's key table is generated from this list (`rampmerge config --keys`).
std::vector<KeyDoc> schema();

// The schema as a Markdown table, one section per TOML table.
std::string schema_markdown();

}  // namespace rampmerge::config
