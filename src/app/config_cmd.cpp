#include <CLI/CLI.hpp>

#include <iostream>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "config/config.hpp"
#include "config/schema.hpp"

namespace rampmerge::app {

void add_config(CLI::App& app, std::function<int()>& run) {
  auto keys = std::make_shared<bool>(false);
  auto check = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("config", "Check a config file, or list every config key");
  cmd->add_flag("--keys", *keys, "Print every key with default, unit, range and origin (Markdown)");
  cmd->add_option("--check", *check, "Validate a config file and print it resolved");
  cmd->callback([&run, keys, check] {
    run = [keys, check] {
      if (!check->empty()) {
        std::cout << config::to_toml(config::load_config(*check));
        return 0;
      }
      if (*keys) {
        std::cout << config::schema_markdown();
        return 0;
      }
      throw UsageError("give --keys or --check FILE");
    };
  });
}

}  // namespace rampmerge::app
