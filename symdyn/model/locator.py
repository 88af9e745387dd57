r"""Where an element or key is in the text of a problem file (for messages).

>>> loc = Locator('title = "x"\n\n[[element]]\nkind = "mass"\nname = "M"\n')
>>> loc.element(0, "name"), loc.key(None, "title")
(5, 1)
"""

from __future__ import annotations

import re

__all__ = ["Locator"]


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
