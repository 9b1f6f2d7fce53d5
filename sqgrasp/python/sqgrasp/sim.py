"""The simulator as an environment (docs/python.md); filled in by the sim work."""
