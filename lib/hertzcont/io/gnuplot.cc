#include <cstdio>
#include <stdexcept>

#include "hertzcont/io/detail/gnuplot.h"

namespace hertzcont::detail {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string Full(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

std::string GnuplotOutput(const std::string& path) {
  std::string terminal;
  if (EndsWith(path, ".png")) {
    terminal = "pngcairo size 1100,750 font 'DejaVu Sans,12'";
  } else if (EndsWith(path, ".svg")) {
    terminal = "svg size 1100,750 dynamic font 'DejaVu Sans,12'";
  } else {
    throw std::invalid_argument("--plot = '" + path + "' must end in .png or .svg");
  }
  return "set terminal " + terminal + "\nset output '" + path + "'\n";
}

void RunGnuplot(const std::string& script) {
  FILE* pipe = popen("gnuplot 1>&2", "w");
  if (pipe == nullptr) throw std::runtime_error("cannot start gnuplot (install gnuplot-nox)");
  std::fwrite(script.data(), 1, script.size(), pipe);
  const int status = pclose(pipe);
  if (status != 0) {
    throw std::runtime_error("gnuplot failed (exit status " + std::to_string(status) +
                             "); is gnuplot-nox installed?");
  }
}

}  // namespace hertzcont::detail
