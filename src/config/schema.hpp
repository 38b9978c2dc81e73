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
  std::string paper_value;  // the paper's value where our default departs from it (else empty)
};

// The keys whose default departs from the paper's value, with that value as TOML text
// (docs/model.md §7: a default may beat the paper once measured on 3+ seeds;
// configs/paper/<scene>.toml set these keys back). The key table marks them "[default; paper: X]".
struct PaperValue {
  std::string_view key;
  std::string_view value;
};
const std::vector<PaperValue>& paper_departures();

// Every key of the config file, in file order, with its default, unit, range and origin.
// docs/config.md's key table is generated from this list (`rampmerge config --keys`).
std::vector<KeyDoc> schema();

// The schema as a Markdown table, one section per TOML table.
std::string schema_markdown();

}  // namespace rampmerge::config
