// The program itself, apart from main(): `sightline` and `python3 -m sightline` run this one
// function, so the commands exist once.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "command.hpp"
#include "common.hpp"
#include "sightline/types.hpp"

namespace sightline::cli {

int run(int argc, char** argv) {
  CLI::App app{"Sightline: vision-based obstacle avoidance for small UAVs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", SIGHTLINE_VERSION);
  auto commands = all_commands();
  std::vector<CLI::App*> apps;
  for (auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command->name(), command->description());
    command->add_options(*sub);
    apps.push_back(sub);
  }
  CLI11_PARSE(app, argc, argv);
  for (std::size_t i = 0; i < commands.size(); ++i) {
    if (!apps[i]->parsed()) continue;
    try {
      return commands[i]->run();
    } catch (const Error& e) {
      std::fprintf(stderr, "sightline %s: error: %s\n", commands[i]->name().c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sightline %s: internal error: %s\n", commands[i]->name().c_str(),
                   e.what());
      return 1;
    }
  }
  return 0;
}

}  // namespace sightline::cli
