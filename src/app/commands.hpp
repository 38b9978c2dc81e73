#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace rampmerge::dist {
class Ranks;
}

namespace rampmerge::app {

// Each subcommand registers itself on the app; its callback stores the work to run in `run`.
// train and test also run as the ranks of an MPI job (`mpirun -n N rampmerge ...`).
void add_simulate(CLI::App& app, std::function<int()>& run);
void add_config(CLI::App& app, std::function<int()>& run);
void add_ideal(CLI::App& app, std::function<int()>& run);
void add_test(CLI::App& app, std::function<int()>& run, const dist::Ranks& ranks);
void add_replay(CLI::App& app, std::function<int()>& run);
void add_train(CLI::App& app, std::function<int()>& run, const dist::Ranks& ranks);
void add_select(CLI::App& app, std::function<int()>& run);
void add_sweep(CLI::App& app, std::function<int()>& run, const dist::Ranks& ranks);
void add_inspect(CLI::App& app, std::function<int()>& run);

}  // namespace rampmerge::app
