"""Visual Place Cell Encoding (VPCE): place cells that emerge from appearance alone."""

__version__ = "0.1.0"
