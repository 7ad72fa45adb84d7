"""Disk workspaces (§3.5) computed numerically vs closed forms derived by hand.

Derivation (c = (d, 0)): reachable contacts β = π + ψ with |ψ| < ψ_max, cos ψ_max = (d² + r² − R²)/(2dr).
Realisable force directions cover angles (−ψ_max − α, ψ_max + α); concurrent forces that positively span
the plane exist iff ψ_max + α > π/2, i.e. cos ψ_max < sin α ⇔ d² − 2 d r sin α + r² − R² < 0 ⇔
d < r sin α + (R² − r² cos² α)^½  (the seed prints cos α instead of cos² α).  Accessible: |R − r| < d < R + r.
"""

import numpy as np
import pytest

from jaxsim import disk_workspace_radii
from jaxsim.nonprehensile.workspace import disk_workspace_intervals, seed_radii


def corrected(R, r, a):
    return r * np.sin(a) + np.sqrt(R**2 - r**2 * np.cos(a) ** 2)


@pytest.mark.parametrize("R,r,alpha", [(1.0, 0.5, 0.0), (1.0, 0.8, 0.5), (2.0, 1.0, 1.2)])
def test_radii_match_hand_derivation(R, r, alpha):
    sta, lc = disk_workspace_radii(R, r, alpha)
    assert abs(sta - (R + r)) < 1e-3
    assert abs(lc - corrected(R, r, alpha)) < 1e-3


def test_printed_friction_formula_is_off_but_endpoints_agree():
    R, r, a = 1.0, 0.8, 0.5
    _, lc = disk_workspace_radii(R, r, a)
    assert abs(lc - seed_radii(R, r, a)["controllable_printed"]) > 0.03
    for a in (0.0, np.pi / 2):
        s = seed_radii(R, r, a)
        assert abs(s["controllable_printed"] - s["controllable_corrected"]) < 1e-12


def test_large_disk_gives_annulus_and_centred_frictionless_disk_nothing():
    iv = disk_workspace_intervals(1.0, 1.2, 1.0)
    (lo, hi), = iv["controllable"]
    s, c = np.sin(1.0), np.sqrt(1.0 - 1.44 * np.cos(1.0) ** 2)
    assert abs(lo - (1.2 * s - c)) < 1e-3 and abs(hi - (1.2 * s + c)) < 1e-3
    assert abs(iv["accessible"][0][0] - 0.2) < 1e-3  # no contact while the disk covers the robot's circle
    assert disk_workspace_radii(1.0, 0.5, 0.0, com_offset=0.0) == (0.0, 0.0)
