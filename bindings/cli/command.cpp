#include "command.hpp"

#include "campaign_command.hpp"
#include "fly_command.hpp"
#include "harris_command.hpp"
#include "replay_command.hpp"

namespace sightline::cli {

std::vector<std::unique_ptr<Command>> all_commands() {
  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(std::make_unique<FlyCommand>());
  commands.push_back(std::make_unique<CampaignCommand>());
  commands.push_back(std::make_unique<HarrisCommand>());
  commands.push_back(std::make_unique<ReplayCommand>());
  return commands;
}

}  // namespace sightline::cli
