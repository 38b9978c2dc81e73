#pragma once

#include <pybind11/pybind11.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rampmerge::python {

namespace py = pybind11;

// A standard test as plain values, so that worker processes can be given the same.
struct TestSpec {
  std::filesystem::path config_file;
  std::vector<std::string> overrides;  // "table.key=value"
  std::string ego;                     // an EgoSpec text, or the name of a Python callable
  bool callable = false;               // the ego is a Python callable named `ego`
  std::optional<std::filesystem::path> traffic_checkpoint;
};

// The number of cells of the test's grid. Throws: ConfigError, CheckpointError.
size_t test_cells(const TestSpec& spec);

// Runs the cells of worker `index` of `count` (evaluation::shard_cells) in this process's SUMO,
// with `fn` (obs -> acceleration) as the ego when spec.callable; returns the shard's results as
// text (evaluation::serialize). The GIL is released while SUMO runs. Throws: ConfigError,
// CheckpointError, SumoError, and whatever `fn` raises.
std::string test_shard(const TestSpec& spec, const py::object& fn, int index, int count);

// Assembles the shards' results in grid order, writes the usual report into `out` (if given) and
// returns summary.json's text. Throws: Error (a missing or repeated cell), IoError.
std::string test_summary(const TestSpec& spec, const std::vector<std::string>& shards,
                         const std::optional<std::filesystem::path>& out);

}  // namespace rampmerge::python
