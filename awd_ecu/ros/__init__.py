"""The ECU's ROS 2 adapter: the node (``node``: sensor topics in, commands, ack and
/diagnostics out) and its command messages (``messages``)."""
