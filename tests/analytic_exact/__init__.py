"""Tests of the exact solutions in :mod:`flotsim.analytic` (package, so helper names stay local)."""
