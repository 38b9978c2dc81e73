#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace rampmerge::app {

// Each subcommand registers itself on the app; its callback stores the work to run in `run`.
void add_simulate(CLI::App& app, std::function<int()>& run);
void add_config(CLI::App& app, std::function<int()>& run);
void add_ideal(CLI::App& app, std::function<int()>& run);
void add_test(CLI::App& app, std::function<int()>& run);
void add_replay(CLI::App& app, std::function<int()>& run);
void add_train(CLI::App& app, std::function<int()>& run);
void add_select(CLI::App& app, std::function<int()>& run);

}  // namespace rampmerge::app
