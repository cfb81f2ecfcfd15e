"""auv_graph: the node graph's contract and plumbing: topics, frames, QoS, the scenario header, config schemas, run records, node main."""
