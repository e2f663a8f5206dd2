"""Test oracles: the plain definitions the models' compiled or vectorised paths are checked against (kept beside
the tests, never used by the models)."""
