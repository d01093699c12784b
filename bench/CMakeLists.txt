# Benchmarks (Google Benchmark), each beside a baseline measured in the same run.
