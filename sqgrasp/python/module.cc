// The extension module sqgrasp._sqgrasp; the package's __init__.py re-exports
// it (docs/python.md).

#include "sqgrasp/python/bindings.h"

PYBIND11_MODULE(_sqgrasp, m) {
  using namespace sqgrasp::python;
  m.doc() =
      "sqgrasp's C++ core: readers, superquadrics, fitting, segmentation, grippers, robots, "
      "reachability maps, the planner and the simulator. Import the package `sqgrasp`, "
      "not this module.";
  m.attr("__version__") = SQGRASP_VERSION;
  // In layer order: a module's types exist before the modules above use them.
  BindGeometry(m);
  BindPerception(m);
  BindFitting(m);
  BindGrasp(m);
  BindRobot(m);
  BindPipeline(m);
#ifdef SQGRASP_PYTHON_HAS_SIM
  BindSim(m);
  m.attr("has_sim") = true;
#else
  m.attr("has_sim") = false;
#endif
}
