"""AssociationSettings bound as an object (issue 15): defaults and validation from the C++ struct, the same result as
the keywords, and conflicting or wrong arguments refused naming the argument."""

import numpy as np
import pytest
from test_association import _data, _fit

from hmmotion import association as A
from hmmotion._core import InvalidArgumentError


@pytest.fixture(scope="module")
def model():
    return _fit(_data())


def test_defaults_and_field_validation():
    st = A.AssociationSettings()
    assert (st.states, st.smooth, st.kernels) == ("viterbi", True, "auto")
    st.states = "posterior"
    st.smooth = False
    st.kernels = "scalar"
    assert "posterior" in repr(st) and "False" in repr(st) and "scalar" in repr(st)
    with pytest.raises(InvalidArgumentError, match="states"):
        st.states = "forward"
    with pytest.raises(InvalidArgumentError, match="kernels"):
        st.kernels = "gpu"
    with pytest.raises(InvalidArgumentError, match="states"):
        A.AssociationSettings(states="best")
    assert st.states == "posterior" and st.kernels == "scalar"  # a refused value leaves the field as it was


def test_settings_object_gives_the_keyword_result(model):
    x = _data(1, seed=7)[0]
    for states in ("viterbi", "posterior"):
        for smooth in (True, False):
            kw = A.associate(model, x[:, :1], [0], states=states, smooth=smooth)
            st = A.AssociationSettings(states=states, smooth=smooth, kernels="scalar")
            ob = A.associate(model, x[:, :1], [0], settings=st)
            np.testing.assert_allclose(ob["trajectory"], kw["trajectory"], rtol=1e-9, atol=1e-12)
            assert ob["path"] == kw["path"]
    other = A.associate(model, x[:, :1], [0], settings=A.AssociationSettings(states="posterior"))
    assert not np.allclose(other["gamma"], A.associate(model, x[:, :1], [0])["gamma"])
    eff, body = A.associate_chain(model, model, x[:, :1], [0], [1], [1], settings=A.AssociationSettings(smooth=False))
    eff_kw, body_kw = A.associate_chain(model, model, x[:, :1], [0], [1], [1], smooth=False)
    np.testing.assert_allclose(body["trajectory"], body_kw["trajectory"], rtol=1e-9, atol=1e-12)


def test_bad_settings_arguments_are_refused(model):
    x = _data(1, seed=7)[0]
    with pytest.raises(InvalidArgumentError, match="settings"):
        A.associate(model, x[:, :1], [0], states="posterior", settings=A.AssociationSettings())
    with pytest.raises(InvalidArgumentError, match="settings"):
        A.associate(model, x[:, :1], [0], settings={"states": "posterior"})
    with pytest.raises(InvalidArgumentError, match="smooth"):
        A.associate(model, x[:, :1], [0], smooth="yes")
