#pragma once
/// Internal: running gnuplot on a script, shared by the figure writers.
#include <string>

namespace hertzcont::detail {

/// A number with round-trip precision, for inline data blocks.
std::string Full(double x);

/// "set terminal ...; set output ..." for path (.png or .svg); throws std::invalid_argument
/// for another extension.
std::string GnuplotOutput(const std::string& path);

/// Pipes the script into gnuplot (its messages go to stderr: stdout may carry JSON). Throws
/// std::runtime_error when gnuplot is missing or fails.
void RunGnuplot(const std::string& script);

}  // namespace hertzcont::detail
