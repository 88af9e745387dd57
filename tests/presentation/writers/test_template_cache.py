"""The compiled templates kept between processes (jinja2's bytecode cache in
the user's cache folder): a changed template is never read from the cache,
and a cache that cannot be had changes nothing but speed."""

import os
import subprocess
import sys

CODE = ("import sys; from symdyn.presentation.writers.render import render_template; "
        "print(render_template(sys.argv[1], 'note.md.j2', who='x'), end='')")


def _render(folder, cache):
    env = dict(os.environ, XDG_CACHE_HOME=str(cache))
    return subprocess.run([sys.executable, "-c", CODE, str(folder)], capture_output=True,
                          text=True, check=True, env=env).stdout


def _templates(tmp_path, text):
    folder = tmp_path / "templates"
    folder.mkdir()
    (folder / "note.md.j2").write_text(text)
    return folder


def test_a_changed_template_is_compiled_again(tmp_path):
    folder = _templates(tmp_path, "first {{ who }}\n")
    cache = tmp_path / "cache"
    assert _render(folder, cache) == "first x\n"
    kept = cache / "symdyn" / "templates"
    assert oct(kept.stat().st_mode & 0o777) == "0o700" and any(kept.iterdir())
    assert _render(folder, cache) == "first x\n"          # (from the cache now)
    note = folder / "note.md.j2"
    before = note.stat()
    note.write_text("other {{ who }}\n")                  # same size, same times
    os.utime(note, ns=(before.st_atime_ns, before.st_mtime_ns))
    assert _render(folder, cache) == "other x\n"


def test_no_cache_folder_only_costs_time(tmp_path):
    folder = _templates(tmp_path, "hello {{ who }}\n")
    taken = tmp_path / "cache"
    (taken / "symdyn").mkdir(parents=True)
    (taken / "symdyn" / "templates").write_text("")      # a file where the folder would be
    assert _render(folder, taken) == "hello x\n"
    assert _render(folder, taken) == "hello x\n"
    open_folder = tmp_path / "shared"
    (open_folder / "symdyn" / "templates").mkdir(parents=True, mode=0o777)
    os.chmod(open_folder / "symdyn" / "templates", 0o777)  # not private: not used
    assert _render(folder, open_folder) == "hello x\n"
    assert not any((open_folder / "symdyn" / "templates").iterdir())
