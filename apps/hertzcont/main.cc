// hertzcont: continuation and bifurcation analysis of the Hertzian sphere-plane contact.
// The executable only parses, dispatches and maps errors to exit statuses (SPEC.md).
#include <algorithm>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string_view>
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
  // A run needs one subcommand's options, and registering all of them took 0.7 ms of a 5 ms
  // jumps process (CLI11 builds every option and checks its names against its siblings').
  // When the first argument names a subcommand only that one is registered; otherwise
  // (--help, a typo) all are, so that the listing and the error name them.
  const auto named = std::find_if(commands.begin(), commands.end(), [&](const auto& c) {
    return argc > 1 && std::string_view(argv[1]) == c->name();
  });
  std::vector<std::pair<CLI::App*, Command*>> registered;
  for (auto& command : commands) {
    if (named == commands.end() || command == *named) {
      registered.emplace_back(command->Register(app), command.get());
    }
  }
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
