"""auv_rnf_controller."""
