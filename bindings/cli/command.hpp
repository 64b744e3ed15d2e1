// The one interface every `sightline` subcommand implements, so main() wires none of them by hand.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sightline::cli {

class Command {
 public:
  virtual ~Command() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  // Declares the subcommand's options on its CLI11 app; they are filled in when it parses.
  virtual void add_options(CLI::App& app) = 0;
  // Runs it and returns the exit code: 0 success, 1 internal error, 2 bad input (a sightline::Error
  // thrown from here also means bad input; main() maps it to 2).
  virtual int run() = 0;
};

// Every subcommand, in the order `sightline --help` lists them.
std::vector<std::unique_ptr<Command>> all_commands();

}  // namespace sightline::cli
