"""auv_vehicles: vehicle parameter sets, their linear models, and the designs made for each vehicle (pure; no rclpy)."""
