"""The record of a run and its files: the schema of every dataset (schema.py),
results.h5 (results.py), fields.h5 (fields.py), analysis.h5 (analysis_file.py),
checkpoints (checkpoint.py) and the xarray view (xr.py)."""
