"""rosbag2-layout MCAP bags without rclpy: write, read, inspect and repair.

- :mod:`.writer` ``BagWriter``: a bag directory of ``<name>_N.mcap`` files plus metadata.yaml
- :mod:`.reader` ``iter_messages``, ``iter_decoded``, ``bag_metadata``
- :mod:`.info` ``bag_info``, ``format_info`` (``ros2 bag info``)
- :mod:`.reindex` ``reindex_bag``: repair what a killed recorder left, name what corrupt chunks lost
- :mod:`.losses` ``SequenceGaps``, ``recorded_losses``: messages a recorder did not get
- :mod:`.schema`, :mod:`.qos`, :mod:`.metadata`: the rosbag2 Jazzy formats
- :mod:`.playback`, :mod:`.topics`, :mod:`.options`: player timing, recorder topic
  selection, and the command-line options of ``record`` and ``play``
"""
