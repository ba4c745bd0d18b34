"""The estimation chain without ROS: input guards, readings, gauge prediction.

The nodes wire topics to these objects; the offline bag analysis drives the same objects from
a bag, so both give the same results.
"""
