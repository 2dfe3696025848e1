"""``awd sweep STUDY.yaml``: studies at scale — a study file expanded into runs (grids, random
and Latin-hypercube samples, sensor-noise seeds, per-run overrides by dotted path), run headless
on Dask distributed, results in one Parquet table."""
