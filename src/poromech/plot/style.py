"""The paper's colours and line styles, chosen from a model's parts.

The linear model in blue, the nonlinear-k0 model in red and the
nonlinear-kKC model in green; the intermediate models are dashed, in the
colour of their permeability law (paper Figs. 3, 6, 8 and 11). The style is
chosen from the registry names of the laws (:attr:`poromech.models.Model.parts`),
so any model built from the shipped laws gets the style of its parts.
"""

from __future__ import annotations

import numpy as np

#: Colours of the paper's figures, keyed by permeability law / kinematics.
LINEAR_COLOR = "tab:blue"
CONSTANT_K_COLOR = "tab:red"
KOZENY_CARMAN_COLOR = "tab:green"
OTHER_COLOR = "tab:gray"
#: Colour of the free edge x = delta in the schematic and the animations (paper Fig. 1).
EDGE_COLOR = "tab:orange"
#: Colour of the fluid arrows in the schematic (paper Fig. 1).
FLUID_COLOR = "tab:blue"
#: Colour map of the porosity in the animations.
POROSITY_CMAP = "viridis"

#: Colour of each permeability law (by its registry name) under exact kinematics.
_PERMEABILITY_COLOR = {"constant": CONSTANT_K_COLOR, "kozeny-carman": KOZENY_CARMAN_COLOR}


def model_style(model) -> dict:
    """Line style of a model as in the paper's figures.

    Parameters
    ----------
    model : Model
        Any model; the paper's five get the paper's styles. Others are styled
        by their parts: linear kinematics blue, constant permeability red,
        Kozeny-Carman green; dashed for linear elasticity with exact
        kinematics (the intermediate models).

    Returns
    -------
    dict
        Keyword arguments for ``Axes.plot`` (``color``, ``linestyle``, ``label``).
    """
    return _style(model.parts, model.name)


def _style(parts: tuple, label: str) -> dict:
    """The paper's line style from (elasticity name, permeability name, kinematics)."""
    elasticity, permeability, kinematics = parts
    exact = kinematics == "exact"
    color = _PERMEABILITY_COLOR.get(permeability, OTHER_COLOR) if exact else LINEAR_COLOR
    dashed = exact and elasticity == "linear"
    return {"color": color, "linestyle": "--" if dashed else "-", "label": label}


def _shades(color, n: int) -> list:
    """n colours from light to dark around ``color`` (the paper's sequences of times, loads)."""
    from matplotlib.colors import LinearSegmentedColormap, to_rgb

    base = np.array(to_rgb(color))
    light = 1.0 - 0.22 * (1.0 - base)
    dark = 0.45 * base
    cmap = LinearSegmentedColormap.from_list("shades", [light, base, dark])
    return [cmap(v) for v in (np.linspace(0.0, 1.0, n) if n > 1 else [1.0])]
