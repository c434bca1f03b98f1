#pragma once
/// Shared plumbing of the hertzcont subcommands: exit codes, rig options, output helpers.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hertzcont/core/check.h"  // FormatValue: values in messages as the user gave them
#include "hertzcont/model/physical_rig.h"

namespace hertzcont::app {

/// Exit status of the CLI (SPEC.md): bad input 2, non-convergence 3.
enum ExitCode : int { kExitOk = 0, kExitInternal = 1, kExitBadInput = 2, kExitNotConverged = 3 };

/// A computation that did not converge: reported on stderr, exit status 3, no numbers printed.
class NotConverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws std::invalid_argument("<option> = <value> must <rule>") unless ok.
void RequireOption(bool ok, const std::string& option, double value, const std::string& rule);

/// A subcommand: registers its options, then runs once parsed.
class Command {
 public:
  virtual ~Command() = default;
  virtual const char* name() const = 0;  ///< the subcommand's name on the command line
  virtual CLI::App* Register(CLI::App& app) = 0;
  /// Returns the exit status; throws std::invalid_argument on bad input, NotConverged.
  virtual int Run() = 0;

 protected:
  bool json_ = false;
};

/// Options that describe the physical rig (SI units); defaults are the paper's rig.
struct RigArguments {
  double radius{PhysicalRig{}.sphere_radius};
  double mass{PhysicalRig{}.mass};
  std::optional<double> youngs, poisson, youngs_plane, poisson_plane, damping;
  std::string material{"100C6"};
  std::string plane_material;
  std::string hertz_constant{"hertz"};
  double gravity{PhysicalRig{}.gravity};

  void Register(CLI::App* command);
  /// Validates (with option names in the messages) and builds the rig.
  PhysicalRig ToRig() const;
};

/// Material preset from data/materials.json by name or alias; throws std::invalid_argument.
Material FindMaterial(const std::string& name);

/// JSON description of a reduced rig.
nlohmann::json RigJson(const PhysicalRig& rig, const RigScales& scales);

/// Prints one JSON document on stdout with full double precision.
void PrintJson(const nlohmann::json& document);

/// Formats a number with the given significant digits for tables.
std::string Num(double value, int digits = 10);

/// Prints rows as an aligned table (first row is the header).
void PrintTable(const std::vector<std::vector<std::string>>& rows);

/// Throws std::invalid_argument unless the --plot path ends in .png or .svg.
void RequirePlotPath(const std::string& path);

/// True when stderr is a terminal (progress is shown only then).
bool StderrIsTerminal();

}  // namespace hertzcont::app
