// rampmerge._core: the C++ side of the Python package (src/python/rampmerge/). The Python
// classes (ParallelEnv, GymEnv, VectorEnv, Policy, standard_test) wrap these.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "python/env_core.hpp"
#include "python/policies.hpp"
#include "python/test_shards.hpp"
#include "python/vector_sync.hpp"
#include "rampmerge/version.hpp"
#include "reward/reward.hpp"
#include "scenario/snapshot.hpp"
#include "sumo/session.hpp"

namespace py = pybind11;
using namespace rampmerge;
using namespace rampmerge::python;

namespace {

// rampmerge's errors become the exception classes of rampmerge._errors (ConfigError is also a
// ValueError, SumoError a RuntimeError, ...), so that they can be caught by either name.
void translate_errors() {
  py::register_exception_translator([](std::exception_ptr p) {
    static const py::handle errors = py::module_::import("rampmerge._errors").release();
    const auto raise = [](const char* name, const std::exception& e) {
      PyErr_SetString(errors.attr(name).ptr(), e.what());
    };
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      raise("ConfigError", e);
    } catch (const NetworkError& e) {
      raise("NetworkError", e);
    } catch (const CheckpointError& e) {
      raise("CheckpointError", e);
    } catch (const SumoError& e) {
      raise("SumoError", e);
    } catch (const Error& e) {
      raise("Error", e);
    }
  });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "rampmerge's C++ core: the environment, trained networks and the standard test";
  translate_errors();
  // humans read spdlog on stderr, as in the rampmerge command; only warnings and worse
  if (!spdlog::get("rampmerge")) {
    auto logger = spdlog::stderr_color_mt("rampmerge");
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
    spdlog::set_level(spdlog::level::warn);
  }
  m.attr("__version__") = std::string(kVersion);
  m.attr("git_sha") = std::string(kGitSha);
  m.attr("source_dir") = std::string(RAMPMERGE_SOURCE_DIR);
  {
    // the outcomes in enum order: a vector environment's row holds an outcome as its index here
    py::list names;
    for (const auto& [value, name] : reward::kOutcomeNames.entries) {
      if (size_t(value) != names.size()) throw std::logic_error("kOutcomeNames is not in order");
      names.append(std::string(name));
    }
    m.attr("outcome_names") = py::tuple(names);
    // the lane groups in enum order: a row's final_lane is an index here (255: none)
    py::list lanes;
    for (const auto& [value, name] : scenario::kLaneGroupNames.entries) {
      if (size_t(value) != lanes.size()) throw std::logic_error("kLaneGroupNames is not in order");
      lanes.append(std::string(name));
    }
    m.attr("lane_names") = py::tuple(lanes);
  }
  m.def("sumo_version", &sumo::SumoSession::version, "SUMO's version string");
  m.def(
      "derive_seed",
      [](uint64_t seed, const std::string& name, std::optional<uint64_t> index) {
        return index ? derive_seed(seed, name, *index) : derive_seed(seed, name);
      },
      py::arg("seed"), py::arg("name"), py::arg("index") = py::none(),
      "The project's derive_seed(seed, name[, index]) (core/rng.hpp)");

  py::class_<Core>(m, "Core", "One SUMO-in-the-loop environment (see env_core.hpp)")
      .def(py::init([](const std::filesystem::path& config, std::vector<std::string> overrides,
                       std::optional<uint64_t> seed, std::vector<std::string> traffic_policies,
                       std::optional<int> max_steps,
                       std::optional<std::filesystem::path> traffic_checkpoint, bool ego_only,
                       std::string front_merge_policy) {
             CoreOptions o;
             o.config_file = config;
             o.overrides = std::move(overrides);
             o.seed = seed;
             o.traffic_policies = std::move(traffic_policies);
             o.max_steps = max_steps;
             o.traffic_checkpoint = std::move(traffic_checkpoint);
             o.ego_only = ego_only;
             o.front_merge_policy = std::move(front_merge_policy);
             return std::make_unique<Core>(o);
           }),
           py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("seed") = py::none(), py::arg("traffic_policies") = std::vector<std::string>{},
           py::arg("max_steps") = py::none(), py::arg("traffic_checkpoint") = py::none(),
           py::arg("ego_only") = false, py::arg("front_merge_policy") = "constant")
      .def(
          "reset",
          [](Core& c, std::optional<uint64_t> seed, std::optional<double> ramp_length,
             std::optional<double> differential, std::optional<double> gap,
             std::vector<std::string> policies, bool standard_test,
             std::optional<uint64_t> episode_seed, std::optional<double> speed, std::string mix) {
            Core::Pin pin{ramp_length,   differential, gap,   std::move(policies),
                          standard_test, episode_seed, speed, std::move(mix)};
            return c.reset(seed, pin);
          },
          py::arg("seed") = py::none(), py::arg("ramp_length") = py::none(),
          py::arg("differential") = py::none(), py::arg("gap") = py::none(),
          py::arg("policies") = std::vector<std::string>{}, py::arg("standard_test") = false,
          py::arg("episode_seed") = py::none(), py::arg("speed") = py::none(),
          py::arg("mix") = std::string())
      .def("step", &Core::step, py::arg("actions"))
      .def("step_ego", &Core::step_ego, py::arg("action"))
      .def("step_ego_into", &Core::step_ego_into, py::arg("row"), py::arg("autoreset") = false)
      .def_property_readonly("possible_agents", &Core::possible_agents)
      .def_property_readonly("agents", &Core::agents)
      .def("observation_size", &Core::observation_size, py::arg("agent"))
      .def_property_readonly("action_low",
                             [](const Core& c) { return c.config().scene.limits.a_min_mps2; })
      .def_property_readonly("action_high",
                             [](const Core& c) { return c.config().scene.limits.a_max_mps2; })
      .def_property_readonly(
          "scene",
          [](const Core& c) { return std::string(config::to_string(c.config().scene.kind)); })
      .def_property_readonly("max_steps", [](const Core& c) { return c.config().scene.max_steps; })
      .def_property_readonly("dt", [](const Core& c) { return c.config().scene.limits.dt_s; })
      .def_property_readonly("config_seed", [](const Core& c) { return c.config().seed; })
      .def_property_readonly("done", &Core::done)
      .def_property_readonly("started", &Core::started)
      .def_property_readonly("outcome", &Core::outcome)
      .def_property_readonly("steps", &Core::steps)
      .def_property_readonly("episode_seed", &Core::episode_seed)
      .def_property_readonly("closed", &Core::closed)
      .def("state", &Core::state)
      .def("render_text", &Core::render_text)
      .def("scenario", &Core::scenario)
      .def("close", &Core::close);

  py::class_<Network>(m, "Network", "One trained network of a checkpoint (merge or traffic)")
      .def(py::init<const std::filesystem::path&, const std::string&>(), py::arg("path"),
           py::arg("network") = "merge")
      .def_property_readonly("state_dim", &Network::state_dim)
      .def_property_readonly("path", &Network::path)
      .def_property_readonly("network", &Network::which)
      .def("act", &Network::act, py::arg("obs"))
      .def("act_batch", &Network::act_batch, py::arg("obs"));

  // the vector environment's hand-off (vector_sync.hpp; rampmerge/_vector.py, _worker.py)
  m.attr("sync_slot_size") = int(SyncSlot::kSize);
  m.attr("sync_call") = int(kCallCmd);
  m.attr("sync_final") = int(kStepFinal);
  m.attr("sync_error") = int(kStepError);
  py::class_<SyncParent>(m, "SyncParent", "The parent's side of a vector's hand-off slots")
      .def(py::init<const py::object&, const std::vector<int>&, const std::vector<int>&, int>(),
           py::arg("block"), py::arg("indices"), py::arg("fds"), py::arg("spin_us"))
      .def("post", &SyncParent::post, py::arg("index"), py::arg("cmd"))
      .def("post_steps", &SyncParent::post_steps)
      .def("wait", &SyncParent::wait)
      .def("status", &SyncParent::status, py::arg("index"))
      .def("all_plain", &SyncParent::all_plain)
      .def("release", &SyncParent::release);
  m.def("sync_finish", &sync_finish, py::arg("block"), py::arg("index"), py::arg("status"));
  m.def("sync_serve", &sync_serve, py::arg("core"), py::arg("block"), py::arg("index"),
        py::arg("row"), py::arg("fd"), py::arg("spin_us"));

  m.def(
      "test_cells",
      [](const std::filesystem::path& config, std::vector<std::string> overrides, std::string ego,
         bool callable, std::optional<std::filesystem::path> traffic_checkpoint) {
        return test_cells({config, std::move(overrides), std::move(ego), callable,
                           std::move(traffic_checkpoint)});
      },
      py::arg("config"), py::arg("overrides"), py::arg("ego"), py::arg("callable"),
      py::arg("traffic_checkpoint"));
  m.def(
      "test_shard",
      [](const std::filesystem::path& config, std::vector<std::string> overrides, std::string ego,
         bool callable, std::optional<std::filesystem::path> traffic_checkpoint,
         const py::object& fn, int index, int count) {
        return test_shard(
            {config, std::move(overrides), std::move(ego), callable, std::move(traffic_checkpoint)},
            fn, index, count);
      },
      py::arg("config"), py::arg("overrides"), py::arg("ego"), py::arg("callable"),
      py::arg("traffic_checkpoint"), py::arg("fn"), py::arg("index"), py::arg("count"));
  m.def(
      "test_summary",
      [](const std::filesystem::path& config, std::vector<std::string> overrides, std::string ego,
         bool callable, std::optional<std::filesystem::path> traffic_checkpoint,
         const std::vector<std::string>& shards, std::optional<std::filesystem::path> out) {
        return test_summary(
            {config, std::move(overrides), std::move(ego), callable, std::move(traffic_checkpoint)},
            shards, out);
      },
      py::arg("config"), py::arg("overrides"), py::arg("ego"), py::arg("callable"),
      py::arg("traffic_checkpoint"), py::arg("shards"), py::arg("out"));
}
