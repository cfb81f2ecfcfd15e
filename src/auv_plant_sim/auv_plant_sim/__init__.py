"""auv_plant_sim."""
