"""The serial/parallel twins moved to ``chipsim.solvers.parallel`` (one scheme for every
solver); this name stays for the kernel modules that still import it from here. The objects are
the same (``set_work``'s one process-wide count included)."""

from chipsim.solvers.parallel import (PROBE_EVERY, PROBE_MAX, SERIAL_BELOW,  # noqa: F401
                                      ModeChooser, Twin, set_work, twin)
