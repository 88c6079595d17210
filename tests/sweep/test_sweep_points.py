"""Points of a sweep: parameters -> model and problem, axes and fixed values, point keys."""

import hashlib
import math
import typing

import numpy as np
import pytest

from poromech.laws import ELASTICITY, PERMEABILITY, Hencky
from poromech.material import Material
from poromech.models import MATERIAL_PARAMETERS, MODELS, Kinematics, model
from poromech.problems import Consolidation, FluidDriven
from poromech.sweep import PARAMETERS, make_case, point_key, split_parameters
from poromech.sweep.points import CHOICES, case_errors, grid

# --- points: parameters -> model and problem ---------------------------------------------


@pytest.mark.parametrize(
    "parts, name",
    [
        ({"model": "nonlinear-k0", "permeability": "kozeny-carman"}, "nonlinear-kKC"),
        ({"model": "linear", "kinematics": "exact"}, "intermediate-k0"),
        ({"model": "nonlinear-kKC", "elasticity": "linear"}, "intermediate-kKC"),
        ({"elasticity": "hencky", "permeability": "constant"}, "nonlinear-k0"),
        ({}, "nonlinear-kKC"),
    ],
)
def test_make_case_names_the_papers_models(parts, name):
    mdl, problem = make_case(phi0=0.3, k0=2.0, **parts)
    assert mdl == model(name, material=Material(phi0=0.3, k0=2.0))
    assert problem == Consolidation(0.0)


def test_make_case_builds_other_combinations_and_the_problems():
    mdl, problem = make_case(model="linear", elasticity="hencky", flux=0.1, load=-0.2, M=3.0)
    assert mdl.name == "custom" and mdl.kinematics == "linear"
    assert isinstance(mdl.elasticity, Hencky) and mdl.material.M == 3.0
    assert problem == FluidDriven(flux=0.1, load=-0.2)
    assert make_case(pressure_drop=0.2)[1] == FluidDriven(pressure_drop=0.2)
    assert make_case(problem="consolidation", load=-0.1)[1] == Consolidation(-0.1)


@pytest.mark.parametrize(
    "params, message",
    [
        ({"model": "nonlinear"}, "model = 'nonlinear' is not one of"),
        ({"phio": 0.5}, "unknown parameter 'phio'"),
        ({"permeability": "kc"}, "permeability = 'kc' is not one of"),
        ({"load": "big"}, "load = 'big' must be a real number"),
        ({"problem": "consolidation", "flux": 0.1}, "consolidation problem takes no flux"),
        ({"problem": "fluid-driven"}, "exactly one of pressure_drop and flux, got neither"),
        ({"flux": 0.1, "pressure_drop": 0.1}, "got pressure_drop, flux"),
    ],
)
def test_make_case_rejects_bad_parameters(params, message):
    with pytest.raises(ValueError, match=message):
        make_case(**params)


def test_split_parameters():
    axes, fixed = split_parameters(
        {"model": ["linear"], "load": np.array([0, -0.5]), "phi0": 0.5, "n": range(2), "x": "a"}
    )
    assert axes == {"model": ["linear"], "load": [0.0, -0.5], "n": [0, 1]}
    assert fixed == {"phi0": 0.5, "x": "a"}
    assert isinstance(axes["n"][0], int) and isinstance(axes["load"][0], float)
    for bad, message in [
        ([], "at least one value"),
        ([0, 0.0], "repeat"),
        (np.zeros((2, 2)), "1-D"),
        ([1, "a"], "all be numbers, all strings"),
        (math.nan, "finite"),
        ({"a": 1}, "must be a number, a string or a bool"),
    ]:
        with pytest.raises(ValueError, match=message):
            split_parameters({"p": bad})


def test_point_keys_compare_numbers_as_floats():
    assert point_key({"load": 0, "model": "linear"}) == point_key({"model": "linear", "load": 0.0})
    assert point_key({"load": 0.1}) != point_key({"load": 0.1 + 1e-15})


def test_point_key_is_the_hash_of_the_sorted_parameters():
    # the store format: a store stays resumable only while this is unchanged
    text = '{"load":-0.1,"model":"linear","n":2.0,"on":true}'
    expected = hashlib.sha256(text.encode()).hexdigest()[:24]
    assert point_key({"on": True, "n": 2, "model": "linear", "load": -0.1}) == expected
    assert point_key({"on": True}) != point_key({"on": 1})  # a bool is not a number


def test_grid_lists_every_point_in_c_order_with_the_fixed_values():
    points = grid({"a": [1, 2], "b": ["x", "y", "z"]}, {"c": 0.5})
    assert [index for index, _ in points] == [(i, j) for i in range(2) for j in range(3)]
    assert points[4] == ((1, 1), {"a": 2, "b": "y", "c": 0.5})
    assert grid({}, {"c": 0.5}) == [((), {"c": 0.5})]


def test_make_case_passes_every_material_parameter():
    given = dict(phi0=0.3, M=2.0, Lambda=0.5, k0=3.0, mu=4.0, L=5.0)
    mdl, _ = make_case(**given)
    assert mdl.material == Material(**given)
    assert make_case(poisson=0.25)[0].material == Material(poisson=0.25)


def test_the_choices_are_the_registries():
    assert CHOICES["model"] == tuple(MODELS)
    assert CHOICES["elasticity"] == tuple(ELASTICITY)
    assert CHOICES["permeability"] == tuple(PERMEABILITY)
    assert set(CHOICES["kinematics"]) == set(typing.get_args(Kinematics))
    for name, values in CHOICES.items():
        assert all(value in PARAMETERS[name][1] for value in values), name
    assert case_errors({"permeability": "kc"}) == [
        "permeability = 'kc' is not one of: " + ", ".join(map(repr, PERMEABILITY))
    ]
    # the parts of every model are valid choices, and give the model back
    for spec in MODELS.values():
        mdl, _ = make_case(
            elasticity=spec.elasticity, permeability=spec.permeability, kinematics=spec.kinematics
        )
        assert mdl == spec.build(Material())


def test_parameters_are_the_models_the_materials_and_the_problems():
    model_and_problem = {"model", "elasticity", "permeability", "kinematics", "problem"}
    loads = {"load", "pressure_drop", "flux"}
    assert set(PARAMETERS) == set(MATERIAL_PARAMETERS) | model_and_problem | loads
    assert all(meaning for _, meaning in PARAMETERS.values())
