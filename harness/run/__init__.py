"""The run layer: plugin registries, jobs, the frame loop, records, the store, executors, experiments."""
