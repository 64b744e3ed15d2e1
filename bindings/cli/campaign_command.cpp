#include "campaign_command.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "common.hpp"
#include "sightline/types.hpp"

namespace sightline::cli {

void CampaignCommand::add_options(CLI::App& app) {
  app_ = &app;
  // Every argument, --help included, goes to the Python command unparsed: one parser, one truth.
  app.set_help_flag();
  app.prefix_command();
  app.allow_extras();
}

int CampaignCommand::run() {
  const PythonHandOff python = python_hand_off();
  const std::filesystem::path& package = python.package;
  if (package.empty())
    throw Error(
        "campaign: the sightline Python package was not found (build the python target, or install "
        "it)");
  std::string path = package.string();
  if (const char* existing = std::getenv("PYTHONPATH"); existing != nullptr && *existing != '\0')
    path += ":" + std::string(existing);
  if (setenv("PYTHONPATH", path.c_str(), 1) != 0)
    throw Error("campaign: cannot set PYTHONPATH: " + std::string(std::strerror(errno)));

  std::vector<std::string> args = {python.executable, "-m", "sightline", "campaign"};
  for (const std::string& a : app_->remaining()) args.push_back(a);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  execv(argv[0], argv.data());
  throw Error("campaign: cannot start " + args[0] + ": " + std::strerror(errno));
}

}  // namespace sightline::cli
