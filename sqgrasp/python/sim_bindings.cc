#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {

void BindSim(py::module_& m) { (void)m; }

}  // namespace sqgrasp::python
