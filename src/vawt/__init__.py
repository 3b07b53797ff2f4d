"""vawt: ghost-blade blade-element momentum model of a Darrieus VAWT (Merz 2012).

The physics core: numpy/scipy only, no FMI. SI units and radians throughout.

References
----------
K. O. Merz, "A Method for Analysis of VAWT Aerodynamic Loads under Turbulent Wind and
Platform Motion", Energy Procedia 24 (2012) 44-51, doi:10.1016/j.egypro.2012.06.085.
"""

__version__ = "0.1.0"
