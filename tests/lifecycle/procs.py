"""Finding the processes of one run: every process whose ancestors include the
run's first process, whose session or process group is the run's (it was
started with ``start_new_session=True``, so both are its pid even after its
children are re-parented), remembered by (pid, start time) so that a reused
pid is not mistaken for a survivor."""

from __future__ import annotations

import os
import time
from pathlib import Path


def _stat(pid):
    """(ppid, pgrp, session, state, start time) of ``pid``, or None."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    rest = text[text.rindex(")") + 2:].split()
    # fields from 3 on: state ppid pgrp session ... starttime is field 22
    return int(rest[1]), int(rest[2]), int(rest[3]), rest[0], int(rest[19])


def _all():
    out = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            st = _stat(int(d))
            if st is not None:
                out[int(d)] = st
    return out


class Run:
    """The processes of a run led by ``pid`` (a new session)."""

    def __init__(self, pid):
        self.pid = pid
        self.seen = {}          # pid -> (start time, cmdline)

    def scan(self):
        """Every live process of the run now (and remember them)."""
        procs = _all()
        mine = set()
        changed = True
        while changed:
            changed = False
            for p, (ppid, pgrp, sid, state, start) in procs.items():
                if p in mine or state in "ZX":
                    continue
                if p == self.pid or sid == self.pid or pgrp == self.pid or ppid in mine:
                    mine.add(p)
                    changed = True
        for p in mine:
            if p not in self.seen:
                try:
                    cmd = Path(f"/proc/{p}/cmdline").read_bytes().replace(b"\0", b" ").decode()
                except OSError:
                    cmd = "?"
                self.seen[p] = (procs[p][4], cmd)
        return mine

    def names(self):
        return [cmd for _, cmd in self.seen.values()]

    def survivors(self):
        """The remembered processes still alive (same pid, same start), and any
        live process in the run's session or group."""
        self.scan_group_only = True
        left = []
        procs = _all()
        for p, (start, cmd) in self.seen.items():
            st = procs.get(p)
            if st is not None and st[4] == start and st[3] not in "ZX":
                left.append((p, cmd))
        for p, (ppid, pgrp, sid, state, start) in procs.items():
            if (sid == self.pid or pgrp == self.pid) and state not in "ZX" \
                    and p not in dict(left):
                left.append((p, "?"))
        return left

    def wait_for(self, predicate, timeout):
        """Scan until ``predicate(cmdlines of the live processes)``; True if it held."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            live = self.scan()
            cmds = [self.seen[p][1] for p in live if p in self.seen]
            if predicate(cmds):
                return True
            time.sleep(0.02)
        return False
