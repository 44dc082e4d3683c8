"""Helpers shared by the tests: domains, processes, harness, strategies, reliability."""
