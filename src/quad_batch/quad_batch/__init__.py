"""quad_batch: the batched closed loop (placeholder of branch batchlaws; the engine branch
provides the package)."""
