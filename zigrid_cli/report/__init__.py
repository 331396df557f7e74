"""What a run produces for people: time series, metrics, plots."""
