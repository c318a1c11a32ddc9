"""ChipSim: particle simulation (SPH, MCA) of plasto-elastic solids and chip formation."""

__version__ = "0.1.0"


def __getattr__(name):
    # Lazy, so that `import chipsim.neighbors` does not pay for the whole package.
    if name == "Simulation":
        from chipsim.simulation import Simulation
        return Simulation
    raise AttributeError(name)
