"""quad_common."""
