"""symdyn export on the command line: the bad inputs of variants and build give
the same one-line errors, and nothing partial is ever left in OUT."""

from __future__ import annotations

import os
import shutil

import pytest

from conftest import EXAMPLES
from symdyn.cli import main

P1 = str(EXAMPLES / "ps3" / "problem1.toml")


def _err(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    return code, err


def _export(src, out, *more, to="qti"):
    return ["export", str(src), "--to", to, "--count", "2", "--seed", "3", "-o", str(out),
            *more]


def _variants(src, out, *more):
    return ["variants", str(src), "--count", "2", "--seed", "3", "-o", str(out), *more]


@pytest.mark.parametrize("case", ["missing problem", "count", "duplicate student",
                                  "missing roster", "roster without student column"])
def test_the_errors_of_variants(case, tmp_path, capsys):
    src, more = P1, []
    count = "2"
    if case == "missing problem":
        src = tmp_path / "nope.toml"
    elif case == "count":
        count = "0"
    elif case == "duplicate student":
        (tmp_path / "r.csv").write_text("student\na\na\n")
        more = ["--roster", str(tmp_path / "r.csv")]
    elif case == "missing roster":
        more = ["--roster", str(tmp_path / "none.csv")]
    else:
        (tmp_path / "r.csv").write_text("name\na\n")
        more = ["--roster", str(tmp_path / "r.csv")]
    v = _variants(src, tmp_path / "v", *more)
    e = _export(src, tmp_path / "e", *more)
    v[v.index("--count") + 1] = e[e.index("--count") + 1] = count
    code_v, err_v = _err(capsys, v)
    code_e, err_e = _err(capsys, e)
    assert code_e == code_v == 1
    assert len(err_e) == 1 and err_e == err_v
    assert not (tmp_path / "e").exists()


def test_an_empty_folder_is_refused_as_build_refuses_it(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    code_b, err_b = _err(capsys, ["build", str(tmp_path / "empty"), "-o", str(tmp_path / "b")])
    code_e, err_e = _err(capsys, _export(tmp_path / "empty", tmp_path / "e"))
    assert code_e == code_b == 1 and err_e == err_b and len(err_e) == 1
    assert "holds no problem files" in err_e[0]
    assert not (tmp_path / "e").exists()


def test_an_unknown_platform_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(_export(P1, tmp_path / "e", to="blackboard"))
    assert exc.value.code == 2
    assert "invalid choice: 'blackboard'" in capsys.readouterr().err


def test_a_folder_that_is_not_an_export_is_left_alone(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    code, err = _err(capsys, _export(P1, out))
    assert code == 1 and len(err) == 1 and "not empty and not an earlier export" in err[0]
    assert os.listdir(out) == ["notes.txt"]


def test_a_failed_export_leaves_the_earlier_one_and_no_temporary_folder(tmp_path, capsys,
                                                                        monkeypatch):
    out = tmp_path / "e"
    assert main(_export(P1, out, "-q")) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert ".symdyn-export" in before and "quizzes.zip" in before
    real = os.replace

    def fail(a, b):                     # the new export's rename into place is interrupted
        if str(b) == str(out) and ".old." not in str(a):
            raise KeyboardInterrupt
        return real(a, b)
    monkeypatch.setattr(os, "replace", fail)
    assert main(_export(P1, out, "-q")) == 130
    monkeypatch.setattr(os, "replace", real)
    capsys.readouterr()
    # the earlier export is back in place, and no temporary folder is left
    assert [p.name for p in tmp_path.iterdir()] == ["e"]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_an_export_replaces_an_earlier_one(tmp_path, capsys):
    out = tmp_path / "e"
    assert main(_export(P1, out, to="moodle")) == 0
    assert "exported to moodle" in capsys.readouterr().err
    assert main(_export(P1, out, "-q", to="qti")) == 0
    assert sorted(p.name for p in out.iterdir()) == [".symdyn-export", "quizzes.zip"]
    assert [p.name for p in tmp_path.iterdir()] == ["e"]
    shutil.rmtree(out)
