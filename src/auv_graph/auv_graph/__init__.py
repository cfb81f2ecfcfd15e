"""auv_graph: the node graph's contract and plumbing.

Topics, frames, QoS, the scenario header, config schemas, run records, node main.
"""
