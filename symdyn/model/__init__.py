"""Stage 1, the model: what the instructor describes.

Takes a problem file (TOML text) or a dict; returns a validated
:class:`~symdyn.model.problem.Problem`: its elements (frozen dataclasses
that own their elemental laws), parameters, inputs, ``[initial]`` values and
requested outputs.

* :mod:`.domains`: the analogies as one table (domain -> through/across
  names, symbols, units, element kinds). A new element kind goes here.
* :mod:`.elements`: one-ports, sources, two-ports and input functions. A new
  input shape goes in :class:`~symdyn.model.elements.Input`.
* :mod:`.twoports`: the named two-ports (lever, gear pair, ...) as
  transformers or gyrators. A new two-port goes here.
* :mod:`.parser`: the safe expression parser (no Python is ever evaluated).
* :mod:`.problem`: reading and validating a problem file.
"""
