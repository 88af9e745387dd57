"""The compiled templates kept between processes (jinja2's bytecode cache):
a changed template is never read from the cache, and a cache that cannot be
had changes nothing but speed."""

import os
import subprocess
import sys

CODE = ("import sys; from symdyn.presentation.render import render_template; "
        "print(render_template(sys.argv[1], 'note.md.j2', who='x'), end='')")


def _render(folder, env=None):
    return subprocess.run([sys.executable, "-c", CODE, str(folder)], capture_output=True,
                          text=True, check=True, env=env).stdout


def test_a_changed_template_is_compiled_again(tmp_path):
    folder = tmp_path / "templates"
    folder.mkdir()
    note = folder / "note.md.j2"
    note.write_text("first {{ who }}\n")
    assert _render(folder) == "first x\n"
    assert _render(folder) == "first x\n"          # (from the cache now)
    stat = note.stat()
    note.write_text("other {{ who }}\n")           # same size, same times
    os.utime(note, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert _render(folder) == "other x\n"


def test_no_private_cache_folder_only_costs_time(tmp_path):
    folder = tmp_path / "templates"
    folder.mkdir()
    (folder / "note.md.j2").write_text("hello {{ who }}\n")
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    # jinja2's private folder is taken by a file: it refuses to cache there
    (tmp / f"_jinja2-cache-{os.getuid()}").write_text("")
    env = dict(os.environ, TMPDIR=str(tmp))
    assert _render(folder, env) == "hello x\n"
    assert _render(folder, env) == "hello x\n"
    assert sorted(p.name for p in tmp.iterdir()) == [f"_jinja2-cache-{os.getuid()}"]
