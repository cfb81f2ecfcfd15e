# Defaults for the node graph in realtime (`auv launch --mode realtime`), ROS 2 params-file
# format. `/**/<node>` matches the node in any namespace. `scenario` comes from the command line.
/**/plant_sim:
  ros__parameters:
    mode: realtime
    rate_hz: 100.0           # Hz: plant integration on a wall-clock timer
    command_timeout: 0.5     # s: no valid command for this long -> fins neutral
    start_timeout: 30.0      # s: wait this long for the controller
    output_dir: ""
/**/reference:
  ros__parameters:
    mode: realtime
    lead_steps: 10           # samples published beyond the preview horizon (in batches)
/**/controller:
  ros__parameters:
    mode: realtime
    measurement_timeout: 0.5 # s: no valid measurement for this long -> fins neutral
