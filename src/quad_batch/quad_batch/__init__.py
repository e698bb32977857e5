"""quad_batch: the closed loop of B cases at once, as numpy arrays over the batch."""
