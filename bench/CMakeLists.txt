# Google Benchmarks (see docs/performance.md).
