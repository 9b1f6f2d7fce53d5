#include "sqgrasp/common/option_checks.h"

#include <stdexcept>
#include <string>

#include "sqgrasp/common/format.h"

namespace sqgrasp {

void CheckOption(bool ok, std::string_view owner, std::string_view field, double value,
                 std::string_view rule) {
  if (ok) return;
  throw std::invalid_argument(std::string(owner) + ": " + std::string(field) + " is " +
                              FormatNumber(value) + "; " + std::string(rule) + ".");
}

}  // namespace sqgrasp
