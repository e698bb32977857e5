"""quad_bringup."""
