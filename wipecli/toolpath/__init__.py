"""Tool paths: TCP poses in the world frame labelled by segment, and the ideal path of an
SDG (the Cartesian level: the TCP exactly on the graph, default yaw)."""
