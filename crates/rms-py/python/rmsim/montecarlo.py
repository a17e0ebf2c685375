"""``python -m rmsim.montecarlo``: the command over :func:`rmsim.montecarlo` and
:func:`rmsim.sweep` (its code and options: :mod:`rmsim._montecarlo_command`).

Run it with ``-m``. From Python, ``rmsim.montecarlo`` is the function: importing this
module by name would replace the function on the package, so that import is refused.
"""

import sys

if __name__ != "__main__":
    raise ImportError(
        "rmsim.montecarlo is the function (rmsim.montecarlo(...)) and `python -m rmsim.montecarlo` the command;"
        " the command's code is rmsim._montecarlo_command"
    )

from rmsim._montecarlo_command import main

sys.exit(main())
