"""A step too coarse for the stiffest wheel contact is split into substeps."""

from __future__ import annotations

import math

import numpy as np

from simcore.dynamics import kernels as kn
from simcore.dynamics import patch_record as pr
from simcore.indices.quality import step_size


def _rec(N, pen, NW=1, K2=3):
    rec = np.zeros((NW, 2, K2, pr.NPR))
    rec[0, 1, 0, pr.PR_N] = N
    rec[0, 1, 0, pr.PR_PEN] = pen
    return rec


def test_substeps_follow_the_contact_period():
    mass = np.array([1400.0])
    ws_body = np.array([0])
    dt = 2.5e-4
    # no contact, or a soft one: one step
    assert kn.substeps_needed(_rec(0.0, 0.0), ws_body, mass, dt) == 1
    assert kn.substeps_needed(_rec(100e3, 1.3e-4), ws_body, mass, dt) == 1
    # a stiff one (k = 1.5 N / pen = 1.5e10 N/m): period 2 pi sqrt(700 / k)
    N, pen = 1.0e6, 1.0e-4
    T = 2 * math.pi * math.sqrt(700.0 / (1.5 * N / pen))
    expect = math.ceil(kn.SUBSTEP_STEPS_PER_PERIOD * dt / T)
    assert 1 < expect <= kn.MAX_SUBSTEPS
    assert kn.substeps_needed(_rec(N, pen), ws_body, mass, dt) == expect
    assert kn.substeps_needed(_rec(N, 1e-7), ws_body, mass, dt) == kn.MAX_SUBSTEPS


def test_the_step_check_counts_the_substeps():
    n = 4
    patch = np.zeros((n, 1, 2, 3, pr.NPR))
    patch[:, 0, 1, 0, pr.PR_N] = 1.0e6
    patch[:, 0, 1, 0, pr.PR_PEN] = 1.0e-4
    s_w = np.zeros((n, 1))
    dt = 2.5e-4
    coarse = step_size(patch, [1400.0], dt, s_w, 10.0)
    assert coarse["exceeded"] and coarse["count"] == 2 * n // 2
    sub = np.full(n, kn.substeps_needed(patch[0], np.array([0]), np.array([1400.0]), dt))
    split = step_size(patch, [1400.0], dt, s_w, 10.0, sub)
    assert not split["exceeded"] and split["value"] >= 10.0
    assert split["most_substeps"] == sub[0]
