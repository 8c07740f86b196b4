"""The names of the clusterings that form place cells, on the standard library only, so
that the config (which every job imports) and the tables share them without loading
scikit-learn. `VisualPlaceCells(clustering=...)` implements each."""

KMEANS = "kmeans"  # the paper's
CLUSTERINGS = (KMEANS, "agglomerative", "gmm", "motion")
