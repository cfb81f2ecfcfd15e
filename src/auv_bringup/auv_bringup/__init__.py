"""auv_bringup."""
