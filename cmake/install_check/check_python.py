"""The installed Python package imports from the prefix and plans on a cloud.

Run by cmake/InstallCheck.cmake as: python3 check_python.py PREFIX
"""

import sys

import numpy as np

import sqgrasp

prefix = sys.argv[1]
if not sqgrasp.__file__.startswith(prefix):
    sys.exit(f"sqgrasp was imported from {sqgrasp.__file__}, not from {prefix}")
# A 40 cm table 0.8 m in front of the camera, and a 6 cm cube on it.
u, v = np.meshgrid(np.linspace(-0.2, 0.2, 81), np.linspace(-0.2, 0.2, 81))
table = np.stack([u.ravel(), np.full(u.size, 0.1), 0.8 + v.ravel()], axis=1)
s, t = np.meshgrid(np.linspace(-0.03, 0.03, 13), np.linspace(-0.03, 0.03, 13))
top = np.stack([s.ravel(), np.full(s.size, 0.04), 0.8 + t.ravel()], axis=1)
front = np.stack([s.ravel(), 0.07 + t.ravel(), np.full(s.size, 0.77)], axis=1)
result = sqgrasp.Planner().plan(np.vstack([table, top, front]))
print(f"installed sqgrasp {sqgrasp.__version__}: {len(result.objects)} object(s), "
      f"{len(result)} grasp(s)")
if len(result.objects) != 1:
    sys.exit(f"expected one object on the table, found {len(result.objects)}")
