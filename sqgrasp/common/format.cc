#include "sqgrasp/common/format.h"

#include <sstream>

namespace sqgrasp {

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string FormatNumber(double value, int precision) {
  std::ostringstream out;
  out.precision(precision);
  out << value;
  return out.str();
}

}  // namespace sqgrasp
