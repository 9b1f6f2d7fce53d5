#pragma once

#include <string>

namespace sqgrasp {

/// A number as messages show it: std::ostream's default form (6 significant
/// digits, "0.005", "1e-09", "inf", "nan").
std::string FormatNumber(double value);

/// The same with `precision` significant digits (17 round-trips a double).
std::string FormatNumber(double value, int precision);

}  // namespace sqgrasp
