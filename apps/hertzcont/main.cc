// hertzcont: continuation and bifurcation analysis of the Hertzian sphere-plane contact.
// The executable only parses, dispatches and maps errors to exit statuses (SPEC.md).
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "commands.h"
#include "common.h"

int main(int argc, char** argv) {
  using namespace hertzcont::app;
  CLI::App app{
      "hertzcont: frequency responses, jumps and contact loss of the Hertzian sphere-plane "
      "contact (Sabot, Krempf, Janolin, JSV 1998)"};
  app.require_subcommand(1);
  std::vector<std::unique_ptr<Command>> commands = MakeCommands();
  std::vector<std::pair<CLI::App*, Command*>> registered;
  for (auto& command : commands) registered.emplace_back(command->Register(app), command.get());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "hertzcont: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  try {
    for (auto& [sub, command] : registered) {
      if (sub->parsed()) return command->Run();
    }
    return kExitInternal;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hertzcont: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const NotConverged& e) {
    std::cerr << "hertzcont: not converged: " << e.what() << "\n";
    return kExitNotConverged;
  } catch (const std::exception& e) {
    std::cerr << "hertzcont: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
