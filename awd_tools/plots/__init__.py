"""Figures (matplotlib, no display): a run's summary (``run``), an analysed bag's figure set
(``analysis``), the differential rig (``rig``)."""
