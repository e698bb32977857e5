"""quad_control."""
