"""Helpers for the packages' tests: shared fixtures, loader mutations, the paper's plans.

A package of its own so that no production module imports pytest or carries test data.
It depends on no cohab package of code (only on the cohab_scenarios data, found through the
ament index), so the tests of every package, cohab_core's included, can use it.
"""
