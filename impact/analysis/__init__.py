"""Analyses of the face built on the prediction chain: maps and sweet spots, comparisons of rackets,
the rebound report, intervals from replicas, the comparison of the two methods, time histories.
Above the chain; below the views (:mod:`impact.views`), which draw their results."""
