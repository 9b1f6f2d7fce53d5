#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {

void BindFitting(py::module_& m) { (void)m; }

}  // namespace sqgrasp::python
