"""The names of the sparsity variants, on the standard library only, so that the config
check and the Snakefile (which every Snakemake start parses) name the dense cells without
loading scikit-learn. `vpce.analysis.sparsity` applies the variants."""

DENSE = "dense"  # the unsparsified cells' name when no configured variant has sparsity `none`


def dense_variant_name(variants: list[dict]) -> str:
    """The name the dense cells go by in per-variant tables: the `none` variant's, else DENSE."""
    return next((variant["name"] for variant in variants if variant["sparsity"] == "none"), DENSE)
