"""ROS 2 interop: rmw_zenoh's conventions (rmw_zenoh), the standard messages' CDR and type hashes (cdr,
messages), and the bridge that gives a scenario a ROS 2 node (bridge; docs/ros2.md)."""
