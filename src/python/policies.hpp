#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <filesystem>
#include <memory>
#include <string>

#include "agent/ddpg_agent.hpp"
#include "policy/policy.hpp"

namespace rampmerge::python {

namespace py = pybind11;

// One trained network of a training checkpoint (its merge_agent or traffic_agent section), the
// deterministic actor without exploration noise: what `rampmerge test` drives with.
class Network {
 public:
  // Throws: CheckpointError naming the file (missing, unreadable, no such section).
  Network(const std::filesystem::path& checkpoint, const std::string& which);

  int state_dim() const { return agent_.state_dim(); }
  const std::filesystem::path& path() const { return path_; }
  const std::string& which() const { return which_; }

  // The action (m/s^2) for one scaled state vector of state_dim() values.
  // Throws: ValueError (wrong shape, NaN or infinite values).
  double act(const py::handle& obs) const;
  // One action per row of an (n, state_dim()) array.
  py::array_t<double> act_batch(const py::handle& obs) const;

 private:
  std::filesystem::path path_;
  std::string which_;
  agent::DdpgAgent agent_;
};

// A Python callable obs -> acceleration as the merge controller of the standard test. It takes
// the GIL for each call, so the test around it may run without it.
class CallablePolicy final : public policy::Policy {
 public:
  CallablePolicy(py::object fn, std::string name) : fn_(std::move(fn)), name_(std::move(name)) {}
  ~CallablePolicy() override {
    py::gil_scoped_acquire gil;
    fn_ = py::object();
  }
  double act(const policy::PolicyInput& in, Rng& rng) override;
  std::string name() const override { return name_; }

 private:
  py::object fn_;
  std::string name_;
};

}  // namespace rampmerge::python
