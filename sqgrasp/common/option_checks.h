#pragma once

#include <string_view>

namespace sqgrasp {

/// The one convention of every options validator (STYLE.md rules 7, 10):
/// unless `ok`, throws std::invalid_argument
///   "<owner>: <field> is <value>; <rule>."
/// e.g. "GraspOptions: friction_coefficient is -1; it must be in [0.001, 10]."
/// `rule` says what the value must be (and, where it helps, what to do).
/// @throws std::invalid_argument when !ok.
void CheckOption(bool ok, std::string_view owner, std::string_view field, double value,
                 std::string_view rule);

/// Whether x is finite and lo <= x <= hi.
constexpr bool IsFiniteIn(double x, double lo, double hi) {
  // NaN fails both comparisons; ±inf fails one of them unless a bound is
  // infinite, hence the explicit test.
  return x >= lo && x <= hi && x - x == 0.0;
}

}  // namespace sqgrasp
