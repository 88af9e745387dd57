"""The drawing of the physical system (``symdyn draw``; the sheet's first figure).

Reads a :class:`~symdyn.model.problem.Problem`; writes SVG (through
schemdraw) and a TikZ picture. :mod:`.drawing` lays the system out from its
graph: each subsystem's bodies in a row (:mod:`.rows`), what spans or
crosses a row (:mod:`.across`: floors, ceilings, arrows), the two-ports
between subsystems (:mod:`.ports`), on the shared coordinates and labels of
:mod:`.parts` and the symbols of :mod:`.symbols` (dry friction's:
:mod:`.friction`); :mod:`.checks` finds what is wrong with a drawing
(overlaps, labels off their parts); :mod:`.tikz` turns it into TikZ.
"""

import sys as _sys


def _schemdraw_without_matplotlib():
    """Import schemdraw with its matplotlib backend left out: the drawing is
    SVG, and where matplotlib is installed (python-control depends on it)
    schemdraw would import it (a third of a second) and write its font cache
    under the user's home on the first run."""
    if "schemdraw" in _sys.modules or "matplotlib" in _sys.modules:
        return                  # already there: nothing to save
    _sys.modules["matplotlib"] = None       # an ImportError for schemdraw's try
    try:
        import schemdraw.elements  # noqa: F401
    finally:
        del _sys.modules["matplotlib"]


_schemdraw_without_matplotlib()
