"""awd_tools: the ``awd`` command (``cli``) and what it runs besides the plant and the ECU:
the bag tools (``bags``: info, analyze, regress, replay), the figures (``plots``: runs,
analysed bags, the differential rig) and the live view (``live``: Foxglove). The only package
that may use both awd_plant and awd_ecu: it builds ECUs through the same entry points as the
plant, and reads JointState messages with the ECU's own reader (awd_ecu.control.joints), so
that a bag is read exactly as the ECU read its frames.
"""
