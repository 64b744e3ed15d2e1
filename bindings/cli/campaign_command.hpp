// `sightline campaign CAMPAIGN.yaml [--runs N] [--out DIR] [--scheduler ADDRESS] [--workers N]
// ...`: a Monte-Carlo campaign of closed-loop flights. Dask is a Python engine, so this command
// hands its arguments to the Python package (`python3 -m sightline campaign`), which owns the
// campaign; the options, exit codes and output are that command's
// (bindings/python/sightline/campaign.py).
#pragma once

#include <string>
#include <vector>

#include "command.hpp"

namespace sightline::cli {

class CampaignCommand final : public Command {
 public:
  std::string name() const override { return "campaign"; }
  std::string description() const override {
    return "Monte-Carlo campaign of sampled scenarios on Dask (LocalCluster or --scheduler): "
           "runs.csv, "
           "campaign.json and figures; `sightline campaign --help` lists the options";
  }
  void add_options(CLI::App& app) override;
  // Replaces this process with the Python interpreter; returns only when that cannot start.
  int run() override;

 private:
  CLI::App* app_ = nullptr;
};

}  // namespace sightline::cli
