"""Open3D interop (docs/python.md); filled in later."""
