#pragma once
/// Input validation helpers: bad user input throws std::invalid_argument with a message
/// naming the offending value; broken internal invariants use assert().
#include <string>
#include <string_view>

namespace hertzcont {

/// Formats a double with enough digits to round-trip (so error messages name the exact value).
std::string FormatValue(double value);
/// Formats a double to `digits` significant digits (%g), for the numbers in notes and reports.
std::string FormatDigits(double value, int digits);

/// Appends "name = value must rule" to *why (if non-null) and returns false when !ok.
bool CheckField(bool ok, std::string_view name, double value, std::string_view rule,
                std::string* why);

/// Throws std::invalid_argument(what) unless ok.
void RequireArgument(bool ok, const std::string& what);
/// The same for a literal message, which then costs nothing when the check passes (as a
/// std::string it had been built on the heap at every call). Not a string_view for both: a
/// view of a string that the call's other argument fills (CheckField(..., &why), why) may
/// be taken before it is filled.
void RequireArgument(bool ok, const char* what);

/// Throws std::invalid_argument("<context>: <why>") when an options struct is invalid.
template <typename Options>
void RequireValid(const Options& options, std::string_view context) {
  std::string why;
  if (!options.IsValid(&why)) RequireArgument(false, std::string(context) + ": " + why);
}

/// Validates a nested options struct: on failure *why becomes "<name>.<its reason>".
template <typename Options>
bool CheckNested(const Options& options, std::string_view name, std::string* why) {
  std::string sub;
  if (options.IsValid(&sub)) return true;
  if (why != nullptr) *why = std::string(name) + "." + sub;
  return false;
}

}  // namespace hertzcont
