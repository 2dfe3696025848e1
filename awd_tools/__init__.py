"""awd_tools: the ``awd`` command (``cli``) and what it runs besides the plant and the ECU:
the bag tools (``bags``: info, analyze, regress, replay) and the figures (``plots``: runs,
analysed bags, the differential rig). The only package that may use both awd_plant and
awd_ecu (it reaches the ECU through the same entry points as the plant).
"""
