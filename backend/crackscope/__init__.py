"""crackscope: stationary crack propagation in a 2-D visco-elastic lattice."""

__version__ = "0.1.0"
