"""What the place cells encode: the paper's experiments and the analyses beyond it."""
