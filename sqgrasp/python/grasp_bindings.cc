#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {

void BindGrasp(py::module_& m) { (void)m; }

}  // namespace sqgrasp::python
