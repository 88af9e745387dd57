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
* :mod:`.problem`: reading and validating a problem file; :mod:`.builder`,
  problems built in Python code, validated the same way.
* :mod:`.units`: values with units (``"5 kg"``), through a whitelist, to exact SI.
* :mod:`.dimensions`: dimensions (exponents of kg, m, s, A, K) of variables,
  element kinds and two-ports, and of expressions term by term; printed in SI.
* :mod:`.roles`: each parameter's dimension from its role, and the units that
  do not fit theirs.
"""
