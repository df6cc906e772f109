"""Stability codes against the previous order, clustering, automatic and manual selection."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.errors import FitError
from modalid.identify.poles import PoleSet
from modalid.identify.stabilization import (AutoRule, Tolerances, average_linkage, clusters, select_auto, select_manual,
                                   stabilize)
from modalid.synth import poles_from_modal

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics


def pole_set(orders):
    """orders: list of lists of (frequency_hz, damping_ratio, vector)."""
    poles = tuple(poles_from_modal([p[0] for p in o], [p[1] for p in o]) for o in orders)
    vecs = tuple(np.array([p[2] for p in o], dtype=complex).reshape(len(o), -1) for o in orders)
    n_vec = vecs[0].shape[1]
    return PoleSet("plscf", (0.0, 1000.0), np.arange(1, len(orders) + 1), poles, vecs, n_vec, 1, 1e-4)


E1, E2, E3 = [1, 0, 0], [0, 1, 0], [0, 0, 1]


def test_status_codes_against_the_previous_order():
    ps = pole_set([
        [(100.0, 0.010, E1), (200.0, 0.02, E2), (300.0, 0.05, E3)],
        [(100.05, 0.0101, E1), (200.1, 0.030, E2), (300.0, 0.01, E1), (500.0, 0.01, E1)],
        [(100.02, 0.0101, E1), (200.1, 0.030, [0, 1, 1]), (300.0, 0.01, E2), (520.0, 0.01, E1)],
    ])
    d = stabilize(ps, Tolerances(frequency=0.01, damping=0.05, vector=0.02))
    got = {(int(o), round(float(f), 2)): str(s) for o, f, s in zip(d.order_index, d.frequency_hz, d.status)}
    assert got[(0, 100.0)] == "o"                   # first order: nothing to compare with
    assert got[(1, 100.05)] == "s"                  # frequency, damping (1 %) and vector stable
    assert got[(1, 200.1)] == "v"                   # damping moved 50 %
    assert got[(1, 300.0)] == "f"                   # damping and vector moved
    assert got[(1, 500.0)] == "o"
    assert got[(2, 200.1)] == "d"                   # MAC([0,1,1], [0,1,0]) = 0.5
    assert got[(2, 520.0)] == "o"                   # 4 % from 500 Hz
    np.testing.assert_allclose(np.linalg.norm(d.vectors, axis=1), 1.0)


def jittered_orders(n_orders=12, seed=0):
    """A close pair (400 and 404 Hz, 1 % apart, different vectors) and a short-lived pole at 600 Hz."""
    rng = np.random.default_rng(seed)
    orders = []
    for k in range(n_orders):
        o = [(400.0 * (1 + 1e-5 * rng.normal()), 0.010 * (1 + 1e-3 * rng.normal()), E1),
             (404.0 * (1 + 1e-5 * rng.normal()), 0.012 * (1 + 1e-3 * rng.normal()), E2)]
        if k in (5, 6, 7):
            o.append((600.0 + 0.01 * k, 0.02, E3))
        orders.append(o)
    return orders


def test_auto_selection_finds_both_modes_of_a_close_pair_and_drops_short_clusters():
    d = stabilize(pole_set(jittered_orders()))
    sel = select_auto(d, AutoRule())
    f = d.frequency_hz[sel.index]
    np.testing.assert_allclose(f, [400.0, 404.0], rtol=1e-4)
    assert list(sel.sizes) == [11, 11]              # stable from the 2nd order on
    # the pole at 600 Hz is stable at 2 orders only: a cluster, but below min_orders
    all_f = [np.median(d.frequency_hz[c]) for c in sel.all_clusters]
    assert any(abs(x - 600) < 1 for x in all_f)
    # representative = member nearest the median frequency and damping
    for c, i in zip(sel.clusters, sel.index):
        fm, zm = np.median(d.frequency_hz[c]), np.median(d.damping_ratio[c])
        dist = np.abs(d.frequency_hz[c] - fm) / fm + np.abs(d.damping_ratio[c] - zm) / zm
        assert i == c[np.argmin(dist)]


def test_without_vectors_a_pair_closer_than_the_cut_merges():
    orders = [[(f, z, [1.0]) for f, z, _ in o] for o in jittered_orders()]
    d = stabilize(pole_set(orders))
    cl = [c for c in clusters(d) if c.size > 3]
    assert len(cl) == 1                             # documented: the frequency alone cannot split 1 %


def test_manual_selection():
    d = stabilize(pole_set(jittered_orders()))
    sel = select_manual(d, [405.0, 399.0])
    np.testing.assert_allclose(d.frequency_hz[sel.index], [400.0, 404.0], rtol=1e-4)
    with pytest.raises(FitError, match="names the same mode"):
        select_manual(d, [399.0, 401.0])
    with pytest.raises(FitError, match="no stable pole within 5% of 500 Hz"):
        select_manual(d, [500.0])


def test_nothing_stable_is_refused():
    d = stabilize(pole_set([[(100.0, 0.01, E1)], [(150.0, 0.01, E1)]]))
    with pytest.raises(FitError, match="no pole is stable"):
        select_auto(d)


def test_average_linkage_and_tolerance_checks():
    x = np.array([0.0, 0.1, 0.2, 5.0, 5.1])
    lab = average_linkage(np.abs(x[:, None] - x[None, :]), 1.0)
    assert len(set(lab[:3])) == 1 and len(set(lab[3:])) == 1 and lab[0] != lab[3]
    with pytest.raises(FitError, match="fit.tol_damping: tolerance must lie in") as e:
        Tolerances(damping=0.0)
    from modalid.settings import as_option
    assert as_option(e.value).place == "option --tol-damping"          # the command line names the flag


def test_fragments_of_one_drifting_pole_are_merged_a_coexisting_neighbour_is_not():
    # a 0.4 %-damped mode at 240 Hz whose vector turns from E1 to [1, 1, 0] at order 8 (a neighbour 1 % above
    # appears and takes part of it): two fragments, disjoint in order, 0.1 % apart -> one mode of 16 orders;
    # the neighbour at 242.4 Hz coexists with it in orders 8-15 and stays a mode of its own
    orders = []
    for k in range(16):
        o = [(240.2 if k < 8 else 240.0, 0.004, E1 if k < 8 else [1, 1, 0])]
        if k >= 8:
            o.append((242.4, 0.004, E2))
        orders.append(o)
    d = stabilize(pole_set(orders))
    raw = [c for c in clusters(d, AutoRule(min_orders=1)) if np.median(d.frequency_hz[c]) < 241]
    assert len(raw) == 1 and raw[0].size == 14          # the first order and the jump at order 8 are not stable
    sel = select_auto(d, AutoRule(min_orders=6))
    np.testing.assert_allclose(d.frequency_hz[sel.index], [240.0, 242.4], atol=0.25)
    assert list(sel.sizes) == [14, 7]


def test_vectors_of_random_phase_are_no_mode():
    # a pole stable over every order whose vector is circularly complex (MPC 0: the signature of a pole that
    # models a band edge or noise) is dropped; a real vector of the same stability is kept
    orders = [[(300.0, 0.01, E1), (500.0, 0.01, [1, 1j, 0])] for _ in range(10)]
    d = stabilize(pole_set(orders))
    sel = select_auto(d, AutoRule())
    np.testing.assert_allclose(d.frequency_hz[sel.index], [300.0])
    assert len(select_auto(d, AutoRule(min_mpc=0.0)).index) == 2


@pytest.mark.parametrize("kw, message", [
    ({"min_orders": 0}, "option --min-orders: must be a whole number >= 1, got 0"),
    ({"keep_fraction": 2.0}, r"option --keep-fraction: must lie in \(0, 1\], got 2"),
    ({"cluster_distance": -1.0}, r"option --cluster-distance: must lie in \(0, 1\], got -1"),
    ({"min_mpc": 1.5}, r"option --min-mpc: must lie in \[0, 1\], got 1.5"),
])
def test_auto_rule_refuses_impossible_settings(kw, message):
    from modalid.errors import FitError
    from modalid.identify.stabilization import AutoRule
    from modalid.settings import as_field, as_option
    place, problem = message.split(": ", 1)
    key = next(iter(kw))
    with pytest.raises(FitError, match=problem) as e:
        AutoRule(**kw)
    assert e.value.place == f"fit.{key}"                                 # the library names the field
    assert as_option(e.value).place == place                            # the command line the flag
    assert as_field(e.value, "campaign.toml").place == f"[fit] {key}"   # a campaign the field
