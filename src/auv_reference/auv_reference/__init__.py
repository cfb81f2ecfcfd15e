"""auv_reference."""
