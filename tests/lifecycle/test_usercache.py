"""symdyn's cache in the user's cache folder (symdyn/usercache.py): where it
lives, that it can be turned off, that an entry of another version is never
read, that a corrupt entry is ignored, removed and made again, and that its
files follow the user's umask in a folder private to the user."""

from __future__ import annotations

import os
import stat

import pytest

import symdyn.usercache as uc


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMDYN_CACHE", str(tmp_path / "c"))
    return tmp_path / "c"


def test_an_entry_comes_back_as_written(cache):
    key = uc.entry_key("what", b"\x00bytes")
    assert uc.read_entry("t", key) is None
    assert uc.write_entry("t", key, b"payload")
    assert uc.read_entry("t", key) == b"payload"
    assert stat.S_IMODE(os.stat(cache / "t").st_mode) == 0o700
    assert [p.name for p in (cache / "t").iterdir()] == [key]     # no scratch file left


def test_the_folder_follows_xdg_and_the_cache_turns_off(tmp_path, monkeypatch):
    monkeypatch.delenv("SYMDYN_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert uc.cache_folder("t") == tmp_path / "xdg" / "symdyn" / "t"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/is/ignored")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert uc.cache_folder("t") == tmp_path / "home" / ".cache" / "symdyn" / "t"
    for off in ("off", "0", "no"):
        monkeypatch.setenv("SYMDYN_CACHE", off)
        assert uc.cache_folder("t") is None
        assert not uc.write_entry("t", "k", b"x") and uc.read_entry("t", "k") is None


def test_another_version_never_reads_an_entry(cache, monkeypatch):
    key = uc.entry_key("the same input")
    uc.write_entry("t", key, b"old")
    monkeypatch.setattr(uc, "__version__", "9.9.9")
    assert uc.entry_key("the same input") != key
    assert uc.read_entry("t", uc.entry_key("the same input")) is None


@pytest.mark.parametrize("damage", ["truncate", "flip", "empty", "garbage"])
def test_a_corrupt_entry_is_ignored_removed_and_made_again(cache, damage):
    key = uc.entry_key("x")
    uc.write_entry("t", key, b"a payload of some length")
    path = cache / "t" / key
    raw = path.read_bytes()
    path.write_bytes({"truncate": raw[:-3], "flip": raw[:-1] + bytes([raw[-1] ^ 1]),
                      "empty": b"", "garbage": b"\x89PNG not an entry"}[damage])
    assert uc.read_entry("t", key) is None
    assert not path.exists()
    assert uc.write_entry("t", key, b"again") and uc.read_entry("t", key) == b"again"


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o077, 0o600), (0o027, 0o640)])
def test_entries_follow_the_umask(cache, mask, mode):
    old = os.umask(mask)
    try:
        key = uc.entry_key(mask)
        uc.write_entry("t", key, b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(cache / "t" / key).st_mode) == mode


def test_a_folder_that_is_not_private_is_not_used(cache):
    (cache / "t").mkdir(parents=True)
    os.chmod(cache / "t", 0o755)
    assert uc.cache_folder("t") is None and not uc.write_entry("t", "k", b"x")


def test_a_folder_keeps_at_most_its_entries(cache, monkeypatch):
    monkeypatch.setattr(uc, "MAX_ENTRIES", 3)
    keys = [uc.entry_key(i) for i in range(5)]
    for i, k in enumerate(keys):
        uc.write_entry("t", k, b"x")
        os.utime(cache / "t" / k, ns=(i * 10**9, i * 10**9))
    uc._prune(cache / "t")
    assert sorted(p.name for p in (cache / "t").iterdir()) == sorted(keys[2:])
