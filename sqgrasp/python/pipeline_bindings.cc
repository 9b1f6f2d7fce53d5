#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {

void BindPipeline(py::module_& m) { (void)m; }

}  // namespace sqgrasp::python
