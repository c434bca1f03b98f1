#include "hertzcont/core/check.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace hertzcont {

std::string FormatValue(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  // Prefer the shortest representation that still round-trips.
  for (int digits = 6; digits < 17; ++digits) {
    char shorter[40];
    std::snprintf(shorter, sizeof shorter, "%.*g", digits, value);
    if (std::strtod(shorter, nullptr) == value) return shorter;
  }
  return buffer;
}

std::string FormatDigits(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

bool CheckField(bool ok, std::string_view name, double value, std::string_view rule,
                std::string* why) {
  if (!ok && why != nullptr) {
    *why = std::string(name) + " = " + FormatValue(value) + " must " + std::string(rule);
  }
  return ok;
}

void RequireArgument(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void RequireArgument(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace hertzcont
