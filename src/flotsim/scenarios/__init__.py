"""Generated test problems that need no data (field-scale stress cases for tests and benchmarks)."""
