"""The sample lab campaigns and the physical truths they are synthesised from (docs/sample_data.rst)."""
