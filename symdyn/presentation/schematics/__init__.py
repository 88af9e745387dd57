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
