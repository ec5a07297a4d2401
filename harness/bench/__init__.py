"""Benchmarks run by ``make bench-*``; each writes a Markdown table under reports/bench/."""
