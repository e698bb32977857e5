"""quad_wind."""
