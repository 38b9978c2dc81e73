#include "python/test_shards.hpp"

#include "env/world.hpp"
#include "evaluation/ego_spec.hpp"
#include "evaluation/standard_test.hpp"
#include "python/env_core.hpp"
#include "python/policies.hpp"
#include "report/test_report.hpp"

namespace rampmerge::python {

namespace {

evaluation::EgoSpec ego_spec(const TestSpec& spec) {
  if (!spec.callable) return evaluation::EgoSpec::parse(spec.ego);
  evaluation::EgoSpec e;
  e.kind = evaluation::EgoSpec::Kind::kFixed;
  e.name = spec.ego;
  return e;
}

// The test's controllers; a callable ego is `fn`, or a stand-in where only the table is needed.
std::unique_ptr<evaluation::StandardTest> make_test(const config::Config& cfg, const TestSpec& spec,
                                                    const py::object& fn) {
  std::unique_ptr<policy::Policy> custom;
  if (spec.callable) {
    if (fn.is_none()) {
      custom = std::make_unique<policy::FixedAccel>(spec.ego, 0.0);
    } else {
      custom = std::make_unique<CallablePolicy>(fn, spec.ego);
    }
  }
  return std::make_unique<evaluation::StandardTest>(cfg, ego_spec(spec), spec.traffic_checkpoint,
                                                    std::move(custom));
}

}  // namespace

size_t test_cells(const TestSpec& spec) {
  const config::Config cfg = load_config(spec.config_file, spec.overrides, std::nullopt);
  return make_test(cfg, spec, py::none())->grid().size();
}

std::string test_shard(const TestSpec& spec, const py::object& fn, int index, int count) {
  if (count < 1 || index < 0 || index >= count)
    throw py::value_error("shard " + std::to_string(index) + " of " + std::to_string(count));
  const config::Config cfg = load_config(spec.config_file, spec.overrides, std::nullopt);
  auto test = make_test(cfg, spec, fn);
  std::string text;
  {
    py::gil_scoped_release release;
    env::World world = env::make_world(cfg);
    const auto results =
        test->run(*world.env, evaluation::shard_cells(test->grid().size(), index, count));
    text = evaluation::serialize(results);
  }
  return text;
}

std::string test_summary(const TestSpec& spec, const std::vector<std::string>& shards,
                         const std::optional<std::filesystem::path>& out) {
  const config::Config cfg = load_config(spec.config_file, spec.overrides, std::nullopt);
  auto test = make_test(cfg, spec, py::none());
  evaluation::EvalTable table = test->empty_table();
  std::vector<evaluation::ShardResults> parsed;
  for (size_t i = 0; i < shards.size(); ++i) {
    parsed.push_back(evaluation::parse_shard(shards[i], "shard " + std::to_string(i)));
  }
  evaluation::assemble(table, parsed);
  if (out) {
    std::filesystem::create_directories(*out);
    report::write_test_report(*out, cfg, table);
  }
  return report::summary_json(cfg, table);
}

}  // namespace rampmerge::python
