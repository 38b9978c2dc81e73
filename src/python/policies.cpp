#include "python/policies.hpp"

#include <cmath>
#include <system_error>

#include "agent/checkpoint.hpp"
#include "core/error.hpp"
#include "python/env_core.hpp"

namespace rampmerge::python {

namespace {

agent::DdpgAgent restore(const std::filesystem::path& checkpoint, const std::string& which) {
  if (which != "merge" && which != "traffic") {
    throw py::value_error("network '" + which + "': expected 'merge' or 'traffic'");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(checkpoint, ec)) {
    throw CheckpointError("checkpoint '" + checkpoint.string() + "': no such file");
  }
  // the trainer's layout: one section per network (training/trainer.cpp)
  const auto file = agent::CheckpointFile::read(checkpoint);
  auto section = file.section(which == "merge" ? "merge_agent" : "traffic_agent");
  return agent::DdpgAgent::restore(section);
}

// The values of `obs` as float32, checked to be rows of `dim` finite values.
py::array_t<float, py::array::c_style> states(const py::handle& obs, int dim, int ndim) {
  py::array_t<float, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obs);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) throw py::value_error("observation: expected an array of numbers");
  const bool ok = a.ndim() == ndim && a.shape(ndim - 1) == dim;
  if (!ok) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
      shape += std::to_string(a.shape(i)) + (a.ndim() == 1 || i + 1 < a.ndim() ? "," : "");
    shape += ")";
    throw py::value_error("observation: expected shape " +
                          std::string(ndim == 1 ? "(" + std::to_string(dim) + ",)"
                                                : "(n, " + std::to_string(dim) + ")") +
                          " for this network, got " + shape);
  }
  const float* p = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(p[i])) throw py::value_error("observation: NaN or infinite value");
  }
  return a;
}

}  // namespace

Network::Network(const std::filesystem::path& checkpoint, const std::string& which)
    : path_(checkpoint), which_(which), agent_(restore(checkpoint, which)) {}

double Network::act(const py::handle& obs) const {
  const auto a = states(obs, state_dim(), 1);
  return agent_.act({a.data(), size_t(state_dim())});
}

py::array_t<double> Network::act_batch(const py::handle& obs) const {
  const auto a = states(obs, state_dim(), 2);
  const py::ssize_t n = a.shape(0);
  py::array_t<double> out(n);
  double* o = out.mutable_data();
  const float* p = a.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    o[i] = agent_.act({p + i * state_dim(), size_t(state_dim())});
  }
  return out;
}

double CallablePolicy::act(const policy::PolicyInput& in, Rng&) {
  py::gil_scoped_acquire gil;
  const auto values = in.obs.values();
  py::array_t<float> obs(py::ssize_t(values.size()));
  std::copy(values.begin(), values.end(), obs.mutable_data());
  const py::object a = fn_(obs);
  return action_value(a, "the ego callable '" + name_ + "'");
}

}  // namespace rampmerge::python
