r"""A problem file's text and structure, read without any mathematics.

The file itself (a regular file of bounded size, UTF-8, TOML:
:func:`read_bytes`, :func:`read_toml`), where each key is in it
(:class:`Locator`, for messages), and every fault that needs no sympy:
unknown tables and keys, title and statement that are not strings, the
shape of the ``[[element]]`` list and of ``[parameters]``, names that are
not identifiers, elements without a kind or nodes, unknown kinds, node
lists of the wrong shape or length, and the ``[solve]`` table's keys. The problem reader (:mod:`symdyn.model.problem`)
runs the same methods, so a fault reads the same whichever finds it.
:func:`check_structure` runs them before sympy is imported: a file whose
faults are all found so, nothing else in it being left for the checks of
values (which need sympy) to read, is refused in about the time the
interpreter takes to start; any other file goes to the problem reader, which
reports every fault at once.

>>> loc = Locator('title = "x"\n\n[[element]]\nkind = "mass"\nname = "M"\n')
>>> loc.element(0, "name"), loc.key(None, "title")
(5, 1)
>>> check_structure({"title": "x", "element": [{"kind": "sprung", "name": "K",
...                  "nodes": ["1", "g"]}]}, file="p.toml")
Traceback (most recent call last):
...
symdyn.errors.ProblemError: p.toml: element K: key kind: unknown kind 'sprung' (did you mean 'spring'?)
"""

from __future__ import annotations

import difflib
import os
import re
import stat
import tomllib

from .domains import GROUND_NAMES, KINDS, Role, is_ground
from ..errors import FileError, ProblemError, ProblemErrors

__all__ = ["Locator", "StructureReading", "check_structure", "read_bytes", "read_toml",
           "nearest", "kind_hint", "reserved_name", "TOP_KEYS", "SOLVE_KEYS", "IDENT",
           "RESERVED_NAMES", "COMMON_KEYS", "LAW_KEYS", "FRICTION_KEYS", "SOURCE_KEYS",
           "FLAG_KEYS", "ELEMENT_KEYS", "TWO_PORT_KINDS", "KIND_SYNONYMS", "MAX_FILE_SIZE",
           "MAX_ELEMENTS", "MAX_FAULTS", "GROUND_NAMES", "read_answer", "MAX_ANSWER_BYTES"]

TOP_KEYS = ("title", "statement", "notes", "parameters", "element", "initial", "solve",
            "variants", "figure", "number", "sheet", "operating_point")
SOLVE_KEYS = ("outputs", "t_end", "reduce", "method", "frequency_response")
MAX_FILE_SIZE = 1_000_000
MAX_ELEMENTS = 400
#: Most faults listed (a line more says how many were left out).
MAX_FAULTS = 50
#: The longest answer file read by ``check --state-equations @FILE`` (or ``--linearization``).
MAX_ANSWER_BYTES = 20_000

IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*")      # fullmatch: no "M\n"
#: Names no problem may declare: ``t`` is the time of every expression.
RESERVED_NAMES = ("t",)

COMMON_KEYS = ("kind", "name", "nodes", "value", "description")
#: The keys of a T- or D-type: its value, or a ``law``.
LAW_KEYS = COMMON_KEYS + ("law",)
#: The keys of Coulomb friction (its forces instead of a value).
FRICTION_KEYS = ("kind", "name", "nodes", "kinetic", "static", "description")
SOURCE_KEYS = ("kind", "name", "nodes", "input", "amplitude", "frequency", "rate",
               "expression", "description")
#: keys of two-ports whose value is a flag or word, not an expression
FLAG_KEYS = {"pivot": str, "reverse": bool, "crossed": bool, "domains": list}
#: Every key an element table may hold (a kind has its own subset).
ELEMENT_KEYS = frozenset(COMMON_KEYS) | frozenset(SOURCE_KEYS) | frozenset(FLAG_KEYS) | {
    "law", "kinetic", "static",
    "ratio", "modulus", "n1", "n2", "l1", "l2", "r", "radius", "area", "Km"}
#: The named two-ports, in the order of :data:`symdyn.model.twoports.TWO_PORTS` (a test
#: holds them equal; their laws, which need sympy, are there).
TWO_PORT_KINDS = ("transformer", "gyrator", "lever", "gear_pair", "belt", "rack_pinion",
                  "piston", "dc_motor", "electrical_transformer")

#: What authors write for a kind (textbooks' names and other tools'), and the kind it is.
KIND_SYNONYMS = {
    "dashpot": "damper", "viscous_damper": "damper", "friction": "damper",
    "viscous_friction": "damper", "inertance": "fluid_inertor", "inerter": "mass",
    "flywheel": "inertia", "rotational_inertia": "inertia", "moment_of_inertia": "inertia",
    "torsion_spring": "torsional_spring", "rotational_spring": "torsional_spring",
    "torsional_damper": "rotational_damper", "force": "force_source",
    "velocity": "velocity_source", "torque": "torque_source",
    "capacitance": "capacitor", "inductance": "inductor", "resistance": "resistor",
    "voltage": "voltage_source", "battery": "voltage_source", "current": "current_source",
    "tank": "fluid_capacitor", "valve": "fluid_resistor", "pipe": "fluid_inertor",
    "pump": "flow_source", "heater": "heat_source", "thermal_mass": "thermal_capacitor",
    "gear": "gear_pair", "gears": "gear_pair", "motor": "dc_motor", "rack": "rack_pinion",
    "rack_and_pinion": "rack_pinion", "ideal_transformer": "transformer",
}


def nearest(word, choices, reader=None):
    if reader is not None and reader.full:      # only counted: no hint looked for
        return None
    m = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f"did you mean {m[0]!r}?" if m else None


def kind_hint(kind, reader=None):
    """'did you mean ...' for an unknown kind: a known synonym, else the
    nearest spelling, else the list of kinds."""
    known = list(KINDS) + list(TWO_PORT_KINDS)
    word = str(kind).strip().lower().replace(" ", "_").replace("-", "_")
    if word in known and word != kind:
        return f"did you mean {word!r}?"
    syn = KIND_SYNONYMS.get(word)
    if syn in known:
        return f"did you mean {syn!r}? a {word.replace('_', ' ')} is a {syn.replace('_', ' ')}"
    return nearest(kind, known, reader) or "the kinds are " + ", ".join(known)


def reserved_name(name, what):
    return (f"the name {name!r} is reserved for time (t is the time variable of every "
            f"expression); give the {what} another name")


class Locator:
    """Finds the line of an element or key in the TOML text (best effort).

    The text is indexed once, so that each look-up is a dictionary access
    (a file of 40,000 keys is read in linear time)."""

    _KEY = re.compile(r"\s*(.+?)\s*=")

    def __init__(self, text):
        self.lines = (text or "").splitlines()
        self.headers = [i + 1 for i, ln in enumerate(self.lines)
                        if ln.strip().startswith("[[element]]")]
        self._keys = None
        self._sections = {}
        self._element_keys = {}

    def _key_of(self, ln):
        m = self._KEY.match(ln)
        return m.group(1) if m else None

    def element(self, index, key=None):
        if index >= len(self.headers):
            return None
        start = self.headers[index]
        if key is None:
            return start
        keys = self._element_keys.get(index)
        if keys is None:
            end = self.headers[index + 1] if index + 1 < len(self.headers) else len(self.lines) + 1
            keys = {}
            for n in range(start, min(end, len(self.lines) + 1)):
                k = self._key_of(self.lines[n - 1])
                if k is not None:
                    keys.setdefault(k, n)
            self._element_keys[index] = keys
        return keys.get(key, start)

    def key(self, section, key=None):
        if self._keys is None:
            self._keys, sect = {}, None
            for n, ln in enumerate(self.lines, 1):
                s = ln.strip()
                if s.startswith("["):
                    sect = s.strip("[]").strip()
                    self._sections.setdefault(sect, n)
                    continue
                k = self._key_of(ln)
                if k is not None:
                    self._keys.setdefault((sect or "", k), n)
        if key is None:
            return self._sections.get(section)
        return self._keys.get((section or "", str(key)))


class StructureReading:
    """The checks of a problem file's structure, and the faults they collect:
    the base of the problem reader (:class:`symdyn.model.problem._ProblemReader`),
    whose later checks, those of values, use the same ``fail`` and ``full``."""

    def __init__(self, data, file=None, text=None):
        self.data = data
        self.file = file
        self.text = text
        self.loc = Locator(text)
        self.errors = []
        self.faults = 0         # every fault found; the first MAX_FAULTS are kept
        self.skipped = False    # values left unread once MAX_FAULTS faults were found

    def fail(self, message, *, element=None, key=None, line=None, hint=None):
        self.faults += 1
        if len(self.errors) < MAX_FAULTS:
            self.errors.append(ProblemError(message, file=self.file, element=element, key=key,
                                            line=line, hint=hint))

    @property
    def full(self):
        """True once MAX_FAULTS faults are kept: the rest are only counted
        (their lines and hints are not looked for)."""
        return len(self.errors) >= MAX_FAULTS

    def raise_faults(self):
        """Raise the faults found (one: itself; more: a ProblemErrors), if any."""
        if not self.errors:
            return
        if len(self.errors) == 1:
            raise self.errors[0]
        errors = list(self.errors)
        if self.faults > len(errors) or self.skipped:
            errors.append(ProblemError(f"only the first {MAX_FAULTS} faults are listed",
                                       file=self.file))
        raise ProblemErrors(errors, file=self.file)

    # -- the checks, in the order the problem reader makes them ----------------
    def table(self):
        """The file's top table, its unknown keys refused."""
        d = self.data
        if not isinstance(d, dict):
            raise ProblemError("the problem is not a table", file=self.file)
        for k in d:
            if k not in TOP_KEYS:
                self.fail(f"unknown key {k!r}", key=k,
                          line=self.loc.key(None, k) or self.loc.key(k),
                          hint=nearest(k, TOP_KEYS, self))
        return d

    def texts(self, d):
        """``(title, statement)``: each a string ('' for one that is not, after a fault)."""
        title = d.get("title", "")
        statement = d.get("statement", "")
        for key, val in (("title", title), ("statement", statement),
                         ("notes", d.get("notes", ""))):     # notes: for authors, never printed
            if not isinstance(val, str):
                self.fail("expected a string", key=key, line=self.loc.key(None, key))
        return (title if isinstance(title, str) else "",
                statement if isinstance(statement, str) else "")

    def raw_elements(self, d):
        """The ``[[element]]`` tables (a list of dicts), at most MAX_ELEMENTS."""
        raw_elements = d.get("element", [])
        if not isinstance(raw_elements, list) or not all(isinstance(e, dict) for e in raw_elements):
            self.fail("expected [[element]] tables", key="element")
            raw_elements = []
        if not raw_elements:
            self.fail("the problem has no elements", key="element",
                      hint="add [[element]] tables with kind, name and nodes")
        if len(raw_elements) > MAX_ELEMENTS:
            raise ProblemError(f"{len(raw_elements)} elements is more than the limit of "
                               f"{MAX_ELEMENTS}", file=self.file, key="element")
        return raw_elements

    def parameters(self, d):
        """The ``[parameters]`` table ({} after a fault)."""
        params = d.get("parameters", {})
        if not isinstance(params, dict):
            self.fail("expected a table of parameters", key="parameters")
            params = {}
        return params

    def parameter_name(self, name):
        """True for a name a parameter may have; else a fault and False."""
        if not IDENT.fullmatch(str(name)):
            self.fail(f"{name!r} is not a name (letters, digits, underscore, starting "
                      "with a letter)", key=str(name), line=self.loc.key("parameters", name))
            return False
        if name in RESERVED_NAMES:
            self.fail(reserved_name(name, "parameter"), key=f"parameters.{name}",
                      line=self.loc.key("parameters", name))
            return False
        return True

    def element_head(self, i, e, seen):
        """``(name, kind, nodes)`` of the element table ``e`` (the ``i``-th), its
        name unused so far (``seen``: name -> "#i"), its kind known and its nodes
        a list of the kind's length; None after a fault."""
        name = e.get("name")
        label = name if isinstance(name, str) and IDENT.fullmatch(name) else f"#{i + 1}"
        kind = e.get("kind")
        if not isinstance(name, str) or not IDENT.fullmatch(name):
            self.fail(f"the name {name!r} is not an identifier (letters, digits, "
                      "underscore, starting with a letter)" if name is not None else
                      "the element has no name", element=label, key="name",
                      line=self.loc.element(i, "name"))
            return None
        if name in RESERVED_NAMES:
            self.fail(reserved_name(name, "element"), element=name, key="name",
                      line=self.loc.element(i, "name"))
            return None
        if name in seen:
            self.fail(f"the name {name!r} is used twice (also element {seen[name]})",
                      element=name, key="name", line=self.loc.element(i, "name"))
            return None
        seen[name] = f"#{i + 1}"
        if kind is None:
            stray = [k for k in e if isinstance(k, str) and k not in ELEMENT_KEYS]
            self.fail("the element has no key 'kind'", element=name, key="kind",
                      line=self.loc.element(i),
                      hint=(f"the key {stray[0]!r} is no key of an element; write kind = "
                            f"\"{e[stray[0]]}\"" if stray and isinstance(e[stray[0]], str)
                            and (e[stray[0]] in KINDS or e[stray[0]] in TWO_PORT_KINDS)
                            else "give kind = \"mass\", \"spring\", ... (see the "
                            "README's table of element kinds)"))
            return None
        if not isinstance(kind, str) or (kind not in KINDS and kind not in TWO_PORT_KINDS):
            self.fail(f"unknown kind {kind!r}", element=name, key="kind",
                      line=self.loc.element(i, "kind"), hint=kind_hint(kind, self))
            return None
        nodes = e.get("nodes")
        nnodes = 4 if kind in TWO_PORT_KINDS else ((1, 2) if KINDS[kind].role == Role.A else 2)
        if nodes is None:
            self.fail("the element has no nodes", element=name, key="nodes",
                      line=self.loc.element(i), hint='give nodes = ["1", "g"]')
            return None
        if not (isinstance(nodes, list) and all(isinstance(n, (str, int)) and
                                                not isinstance(n, bool) for n in nodes)):
            self.fail("nodes must be a list of node names", element=name, key="nodes",
                      line=self.loc.element(i, "nodes"))
            return None
        nodes = tuple(str(n) for n in nodes)
        bad = next((n for n in nodes if is_ground(n)), None)
        if bad is not None:     # g:translational and the like are the grounds' own
            self.fail(f"the node name {bad!r} begins with 'g:', which is kept for the "
                      "grounds of the domains (write g for the ground)", element=name,
                      key="nodes", line=self.loc.element(i, "nodes"))
            return None
        ok = len(nodes) in nnodes if isinstance(nnodes, tuple) else len(nodes) == nnodes
        if not ok:
            want = "1 or 2" if isinstance(nnodes, tuple) else str(nnodes)
            self.fail(f"a {kind} takes {want} nodes, not {len(nodes)}", element=name,
                      key="nodes", line=self.loc.element(i, "nodes"))
            return None
        return name, kind, nodes

    def solve_keys(self, raw):
        """The ``[solve]`` table's keys; False when it is not a table."""
        if not isinstance(raw, dict):
            self.fail("expected a [solve] table", key="solve")
            return False
        for k in raw:
            if k not in SOLVE_KEYS:
                self.fail(f"unknown key {k!r}", key=f"solve.{k}", line=self.loc.key("solve", k),
                          hint=nearest(k, SOLVE_KEYS, self))
        return True

    def structure(self):
        """Every check above over the whole file (faults collected, not raised);
        True when the file holds nothing more that the problem reader's checks of
        values would read (no parameter, no element that passed its checks above,
        no initial value, output, end time, variants, figure, operating point,
        number or sheet), so that the faults found are all of the file's."""
        d = self.table()
        self.texts(d)
        raw_elements = self.raw_elements(d)
        params = self.parameters(d)
        for name in params:
            self.parameter_name(name)
        seen, passed = {}, 0
        for i, e in enumerate(raw_elements):
            passed += self.element_head(i, e, seen) is not None
        initial = d.get("initial", {})
        if not isinstance(initial, dict):
            self.fail("expected a table of initial values", key="initial")
            initial = {}
        solve = d.get("solve", {})
        if not self.solve_keys(solve):
            solve = {}
        return not (params or passed or initial or "outputs" in solve or "t_end" in solve
                    or d.get("variants") is not None
                    or any(d.get(k, {}) != {} for k in ("figure", "operating_point", "sheet"))
                    or "number" in d)


def check_structure(data, *, file=None, text=None):
    """Refuse a problem (the parsed TOML) whose structure is wrong, before any
    mathematics, when its faults are all of the file's faults (nothing else in
    it is left for the checks of values to read, which need sympy): a
    ProblemError, or ProblemErrors for more than one, exactly as the problem
    reader would raise. Return None otherwise (the problem reader then finds
    every fault at once)."""
    reader = StructureReading(data, file=file, text=text)
    if reader.structure():
        reader.raise_faults()


def read_bytes(path, limit, what="file"):
    """The bytes of a file a user names, at most ``limit`` of them: a regular
    file, refused unopened when it is a folder, device or FIFO (a FIFO would
    block); else a ProblemError naming the file, ``what`` it is in the message."""
    name = str(path)
    not_regular = ProblemError("not a regular file (a folder, device or FIFO)", file=name)
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            raise not_regular
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise not_regular
            raw = fh.read(limit + 1)      # never more than the limit
    except OSError as exc:
        raise ProblemError(f"cannot read the {what}: {exc.strerror}", file=name) from None
    if len(raw) > limit:
        raise ProblemError(f"the {what} is larger than {limit} bytes", file=name)
    return raw


def read_toml(path, what="file"):
    """``(text, data)`` of a TOML file of symdyn's (a problem file, an index
    file): a regular file of at most :data:`MAX_FILE_SIZE` bytes, UTF-8, TOML;
    else a ProblemError naming the file (and the line of a syntax error),
    ``what`` it is in the message ("the index file is larger than ...")."""
    name = str(path)
    raw = read_bytes(path, MAX_FILE_SIZE, what)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ProblemError(f"the {what} is not UTF-8 text (byte {exc.start})",
                           file=name) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        line = int(m.group(1)) if m else None
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", msg)
        raise ProblemError(f"TOML syntax error: {msg}", file=name, line=line) from None
    return text, data


def read_answer(path):
    """The text of an answer file (``@FILE`` of ``symdyn check``): a regular file
    (a FIFO or a device is refused unopened, never waited on), bounded, UTF-8;
    a FileError otherwise."""
    try:
        data = read_bytes(path, MAX_ANSWER_BYTES, "answer file")
    except ProblemError as exc:
        raise FileError(exc.message, file=path) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise FileError("not UTF-8 text", file=path) from None
