# Defaults for the node graph in lockstep (`auv launch --mode lockstep`), ROS 2 params-file
# format. `/**/<node>` matches the node in any namespace (a bare `<node>:` key would only
# match it in the root namespace). `scenario` comes from the command line.
/**/plant_sim:
  ros__parameters:
    mode: lockstep
    command_timeout: 2.0     # s (wall): a step's command later than this is a fault; the last valid one is used
    start_timeout: 30.0      # s (wall): wait this long for the controller and the reference
    output_dir: ""           # where to write the run ("" = nowhere)
/**/reference:
  ros__parameters:
    mode: lockstep
    use_sim_time: true       # follows the plant's /clock
    lead_steps: 10           # samples published beyond the preview horizon (in batches)
/**/controller:
  ros__parameters:
    mode: lockstep
    measurement_timeout: 2.0 # s (wall): no valid measurement for this long -> fins neutral
