"""Recorded runs (rosbag2/MCAP): what a bag holds (``info``), its series, KPIs and CSV
(``analysis``), an ECU re-run against its frames (``regress``) and republishing it with /clock
(``replay``)."""
