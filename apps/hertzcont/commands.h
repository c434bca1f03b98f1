#pragma once
/// The subcommands of hertzcont, in the order --help lists them.
#include <memory>
#include <vector>

#include "common.h"

namespace hertzcont::app {

std::unique_ptr<Command> MakePhysicalCommand();
std::unique_ptr<Command> MakeBackboneCommand();
std::unique_ptr<Command> MakeSimulateCommand();
std::unique_ptr<Command> MakeFrfCommand();
std::unique_ptr<Command> MakeJumpsCommand();
std::unique_ptr<Command> MakeSweepCommand();
std::unique_ptr<Command> MakeFloquetCommand();
std::unique_ptr<Command> MakeContactLossCommand();

inline std::vector<std::unique_ptr<Command>> MakeCommands() {
  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(MakePhysicalCommand());
  commands.push_back(MakeBackboneCommand());
  commands.push_back(MakeFrfCommand());
  commands.push_back(MakeJumpsCommand());
  commands.push_back(MakeFloquetCommand());
  commands.push_back(MakeContactLossCommand());
  commands.push_back(MakeSweepCommand());
  commands.push_back(MakeSimulateCommand());
  return commands;
}

}  // namespace hertzcont::app
