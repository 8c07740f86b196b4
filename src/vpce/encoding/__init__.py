"""From images to place cells: appearance features and the place-cell ensemble."""
