"""Users' laws for the tests, written as a user would write them.

A plain (not frozen) dataclass cannot be hashed, so the engine caches nothing made from it
(its similarity layers, the node choice): the tests that use it run the uncached paths.
"""

from dataclasses import dataclass

import numpy as np

from poromech.laws import Hencky


@dataclass
class NeoHookean:
    """sigma' = (M/2)(J - 1/J), no lateral stress."""

    def stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return 0.5 * material.M * (J - 1.0 / J)

    def lateral_stress(self, J, material):
        return 0.0 * np.asarray(J, dtype=float)

    def dstress(self, J, material):
        return 0.5 * material.M * (1.0 + 1.0 / np.asarray(J, dtype=float) ** 2)


@dataclass(frozen=True)
class ExponentialPermeability:
    """k = k0 exp(beta (phi - phi0)/(1 - phi0)); beta is the law's own shape parameter."""

    beta: float = 3.0

    def k(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        phi0 = material.phi0
        return material.k0 * np.exp(self.beta * (phi - phi0) / (1.0 - phi0))

    def dk(self, phi, material):
        return self.beta / (1.0 - material.phi0) * self.k(phi, material)


@dataclass(frozen=True)
class StiffHencky(Hencky):
    """A subclass of a shipped law, twice as stiff (its stress, inverse and largest stress
    with it): not a shipped law, so its arithmetic is its own, with no compiled kernel."""

    def stress(self, J, material):
        return 2.0 * super().stress(J, material)

    def lateral_stress(self, J, material):
        return 2.0 * super().lateral_stress(J, material)

    def dstress(self, J, material):
        return 2.0 * super().dstress(J, material)

    def max_stress(self, material):
        return 2.0 * super().max_stress(material)

    def J_of_stress(self, s, material):
        return super().J_of_stress(0.5 * s, material)
