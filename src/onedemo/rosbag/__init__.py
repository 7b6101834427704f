"""ROS 2 bag import: the topic map file and the conversion of a bag into a demonstration log.

An adapter at the edge (STYLE.md principle 2): only this package imports ``rosbags``.
"""
