"""The CI regression check (``awd check``): golden KPIs of direct runs (``golden``), the runs
and their verdicts (``verdict``), the text table (``report``), the JUnit XML (``junit``) and the
command itself (``command``)."""
