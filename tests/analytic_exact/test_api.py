"""The public interface of :mod:`flotsim.analytic`."""

from __future__ import annotations

import inspect

import flotsim.analytic as analytic


def test_all_is_complete_and_importable():
    assert len(analytic.__all__) == len(set(analytic.__all__))
    for name in analytic.__all__:
        assert hasattr(analytic, name), name


def test_every_function_documents_itself_and_takes_g_as_keyword():
    no_gravity = {"bump_bed", "thacker_bed", "thacker_volume", "radial_dam_break_reference",
                  "manning_velocity", "manning_friction_slope"}
    for name in analytic.__all__:
        obj = getattr(analytic, name)
        if not inspect.isfunction(obj):
            continue
        assert obj.__doc__ and len(obj.__doc__) > 40, name
        params = inspect.signature(obj).parameters
        if name in no_gravity:
            continue
        assert "g" in params, name
        assert params["g"].default == 9.81, name
        assert params["g"].kind in (inspect.Parameter.KEYWORD_ONLY,
                                    inspect.Parameter.POSITIONAL_OR_KEYWORD), name
