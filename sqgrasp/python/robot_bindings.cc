#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {

void BindRobot(py::module_& m) { (void)m; }

}  // namespace sqgrasp::python
