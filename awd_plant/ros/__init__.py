"""The plant's ROS 2 adapters: the plant node (``node``), the tick loops and signal handling
(``executor``), the in-process lockstep transport (``lockstep``), the rosbag2/MCAP recorders
(``recorder``), the CDR encoding of the sensor frames (``cdr``), the plant's other messages
(``messages``) and the topic contract (``contract``). Thin: the physics and the runner do the work.
"""
