"""Issue #21: messages that help a new user (each asserted in its new words)."""

import pytest

from symdyn.errors import ProblemError
from symdyn.model.problem import problem_from_dict


def _data(damper=None, outputs=("v_M",), mass_name="M"):
    damper = damper or {"kind": "damper", "name": "b", "nodes": ["1", "g"]}
    return {"title": "x", "parameters": {"M": 5, "b": 2, "F": 10},
            "element": [{"kind": "force_source", "name": "F", "nodes": ["g", "1"],
                         "input": "step"},
                        {"kind": "mass", "name": mass_name, "nodes": ["1"]}, damper],
            "solve": {"outputs": list(outputs)}}


def _message(data):
    with pytest.raises(ProblemError) as info:
        problem_from_dict(data)
    return str(info.value)


def test_a_textbook_name_for_a_kind_is_understood():
    msg = _message(_data({"kind": "dashpot", "name": "b", "nodes": ["1", "g"]}))
    assert "unknown kind 'dashpot'" in msg and "did you mean 'damper'? a dashpot is a damper" in msg


def test_a_kind_in_the_wrong_case_is_named():
    assert "did you mean 'damper'?" in _message(_data({"kind": "Damper", "name": "b",
                                                       "nodes": ["1", "g"]}))


def test_an_unknown_kind_lists_the_kinds():
    msg = _message(_data({"kind": "xyzzy", "name": "b", "nodes": ["1", "g"]}))
    assert "the kinds are mass, spring, damper" in msg and "rack_pinion" in msg


def test_type_instead_of_kind():
    msg = _message(_data({"type": "damper", "name": "b", "nodes": ["1", "g"]}))
    assert "the element has no key 'kind'" in msg
    assert "the key 'type' is no key of an element; write kind = \"damper\"" in msg
    assert "unknown kind None" not in msg


def test_an_output_of_the_wrong_role_suggests_the_same_elements_variable():
    msg = _message(_data(outputs=["T_M"]))           # a mass's force is F_M, not x_M
    assert "did you mean 'F_M'? the variables of M are F_M, v_M, x_M" in msg


def test_an_output_of_an_element_that_does_not_exist_lists_the_elements():
    msg = _message(_data(outputs=["v_bar"]))
    assert "no element is named 'bar'; the elements are F, M, b" in msg
    assert "v_b" not in msg.split("(", 1)[1].split(";")[0]      # no wrong element offered


def test_an_output_in_the_wrong_case():
    assert "did you mean 'v_M'? names are case-sensitive" in _message(_data(outputs=["v_m"]))
