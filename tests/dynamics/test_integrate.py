"""Physics checks of the vehicle-track dynamics (simcore.dynamics.integrate)."""

import numpy as np
import pytest

from simcore.constants import GRAVITY
from simcore.dynamics import patch_record as pr
from simcore.dynamics.integrate import RunSettings, TrackModel, run
from simcore.errors import Cancelled, DerailmentError, DivergenceError, OffTableError
from tests.dynamics.conftest import (
    curve_from, plain_geometry, plain_tables, system_of)

GRAV = GRAVITY


def settings(**kw):
    kw.setdefault("track", TrackModel())
    return RunSettings(**kw)


@pytest.mark.parametrize("vehicle_id,load", [("container_wagon_92t", "loaded"),
                                             ("timber_wagon_2axle", "laden"),
                                             ("timber_wagon_2axle", "tare")])
def test_static_wheel_loads_sum_to_the_weight(vehicle_id, load):
    from simcore.vehicle.catalogue import get_vehicle

    s = system_of(get_vehicle(vehicle_id, load))
    rec = run(s, plain_geometry(), [plain_tables(1e9)], 10.0, 10.0, 10.5, settings())
    Q = rec.wheel[0, :, :, 1].sum()
    assert Q == pytest.approx(s.mass.sum() * GRAV, rel=1e-3)


def test_centred_on_straight_track_no_net_creep_forces(two_axle):
    """Centred on straight track the wheelsets stay put and the creep forces of
    each wheel cancel.  (S1002 on 60E1 1:40 touches in two places at y = 0, on
    slightly different radii, so each of the two patches carries an equal and
    opposite longitudinal force: CONTACT's two-lobed patch has the same
    internal slip, docs/research §4.)"""
    rec = run(two_axle, plain_geometry(), [plain_tables()], 30.0, 10.0, 60.0, settings())
    N = rec.patch[..., pr.PR_N]
    Fx = rec.patch[..., pr.PR_FX].sum(axis=-1)
    Fy = rec.patch[..., pr.PR_FY].sum(axis=-1)
    assert np.abs(Fx).max() < 1e-3 * N.max()
    np.testing.assert_allclose(Fy[..., 0], Fy[..., 1], atol=1e-3 * N.max())  # symmetric
    assert np.abs(rec.ws[:, :, 0]).max() < 1e-9
    assert np.abs(rec.ws[:, :, 3]).max() < 1e-9


def amplitude_ratio(system, V, y0=0.002, seconds=6.0):
    rec = run(system, plain_geometry(), [plain_tables()], V, 10.0, 10.0 + V * seconds,
              settings(), initial_lateral=y0)
    y = rec.ws[:, 0, 0]
    n = y.size
    return np.abs(y[-n // 6:]).max() / np.abs(y[n // 6:n // 3]).max()


def test_disturbance_decays_below_and_grows_above_the_critical_speed(two_axle):
    """The test vehicle (stiff primary suspension, S1002/60E1 1:40) hunts from
    between 175 and 194 km/h (`benchmarks/critical_speed.py --test-vehicle`: amplitude
    ratio 0.05 at 100 km/h, 0.69 at 175, 1.26 at 194, 2.8 at 250).  Before the contact
    point was taken at the wheelset's own roll (issue 8) the sweep gave 500-600 km/h on
    this flexible track: the table's roll at each side's shift reversed the steering."""
    assert amplitude_ratio(two_axle, 100 / 3.6) < 0.5
    assert amplitude_ratio(two_axle, 250 / 3.6) > 0.9


@pytest.mark.parametrize("radius,V", [(500.0, 20.0), (250.0, 12.0)])
def test_curving_forces_balance_the_centrifugal_force(two_axle, radius, V):
    geo = plain_geometry(curve_from(20.0, radius, left=True))
    rec = run(two_axle, geo, [plain_tables()], V, 10.0, 10.0 + V * 6, settings())
    # forces of the wheels on the rails, track frame (+ left)
    Y = rec.wheel[-1, :, 0, 0] - rec.wheel[-1, :, 1, 0]
    assert Y.sum() == pytest.approx(-two_axle.mass.sum() * V**2 / radius, rel=0.01)


def test_sharp_curve_puts_the_leading_outer_wheel_on_its_flange(two_axle):
    geo = plain_geometry(curve_from(20.0, 150.0, left=True))
    rec = run(two_axle, geo, [plain_tables()], 10.0, 10.0, 70.0, settings())
    outer = rec.patch[-1, 0, 1]  # leading wheelset, right (outer) wheel
    loaded = outer[:, pr.PR_N] > 0
    assert np.degrees(outer[loaded, pr.PR_DELTA]).max() > 20.0  # on the flange
    inner = rec.patch[-1, 0, 0]
    assert np.degrees(inner[inner[:, pr.PR_N] > 0, pr.PR_DELTA]).max() < 10.0


def test_halving_the_step_changes_peak_forces_little(two_axle):
    """Flange impact at an abrupt curve entry (the harshest transient of a
    turnout pass): the default step and half of it agree within 3 %."""
    geo = plain_geometry(curve_from(20.0, 200.0, left=True))
    out = []
    dt0 = RunSettings().dt
    for dt in (dt0, dt0 / 2):
        rec = run(two_axle, geo, [plain_tables()], 10.0, 10.0, 50.0,
                  settings(dt=dt, output_every=int(round(5e-3 / dt))))
        Q = rec.wheel[:, :, :, 1]
        Y = rec.wheel[:, :, :, 0]
        out.append((Q.max(), np.abs(Y).max()))
    (q1, y1), (q2, y2) = out
    assert q2 == pytest.approx(q1, rel=0.03)
    assert y2 == pytest.approx(y1, rel=0.03)


def test_left_and_right_curves_are_mirror_images(two_axle):
    recs = []
    for left in (True, False):
        geo = plain_geometry(curve_from(20.0, 300.0, left=left))
        recs.append(run(two_axle, geo, [plain_tables()], 12.0, 10.0, 50.0, settings()))
    a, b = recs
    np.testing.assert_allclose(a.ws[:, :, 0], -b.ws[:, :, 0], atol=2e-6)
    np.testing.assert_allclose(a.wheel[:, :, 0, 1], b.wheel[:, :, 1, 1], rtol=2e-3, atol=50)


def test_derailment_is_a_clear_failure(two_axle):
    """Linear creep theory does not saturate: in a sharp curve the flange climbs
    and the wheelset leaves the contact table's lateral range first: its own error
    (OffTableError, naming the shift and the table's half-width), not a derailment."""
    geo = plain_geometry(curve_from(20.0, 120.0, left=True))
    with pytest.raises(OffTableError, match="outside the contact table at s = ") as e:
        run(two_axle, geo, [plain_tables()], 10.0, 10.0, 80.0, settings(creep_law="linear"))
    assert not isinstance(e.value, DerailmentError)
    assert 20.0 < e.value.position < 100.0
    assert "wheelset_lateral_m" in e.value.state
    assert abs(e.value.lateral_shift) > 0.9 * e.value.table_half_width
    assert f"{e.value.table_half_width * 1e3:.1f} mm" in str(e.value)


def test_progress_and_cancel(two_axle):
    seen = []
    run(two_axle, plain_geometry(), [plain_tables()], 20.0, 10.0, 30.0, settings(),
        on_progress=lambda f, s: seen.append(f))
    assert seen and seen[-1] == pytest.approx(1.0)
    assert all(b >= a for a, b in zip(seen, seen[1:]))
    with pytest.raises(Cancelled):
        run(two_axle, plain_geometry(), [plain_tables()], 20.0, 10.0, 30.0, settings(),
            should_stop=lambda: True)


def test_a_failed_or_cancelled_run_carries_its_record_so_far(two_axle):
    geo = plain_geometry(curve_from(20.0, 120.0, left=True))
    with pytest.raises(DivergenceError) as e:
        run(two_axle, geo, [plain_tables()], 10.0, 10.0, 80.0, settings(creep_law="linear"))
    rec = e.value.record
    assert rec.t.size > 10 and rec.wheel.shape[0] == rec.t.size
    # the record ends where the failure happened, not at the preallocated end
    assert rec.s_ref[-1] <= e.value.position + 1e-9
    assert np.all(np.diff(rec.t) > 0)
    stops = iter([False, False, True])
    with pytest.raises(Cancelled) as c:
        run(two_axle, plain_geometry(), [plain_tables()], 20.0, 10.0, 30.0, settings(),
            should_stop=lambda: next(stops))
    assert 0 < c.value.record.t.size and c.value.record.steps > 0


# --- chunking: the heartbeat never starves (issue 10) ------------------------------

from hypothesis import given, settings as hyp_settings, strategies as st  # noqa: E402

from simcore.dynamics.integrate import chunk_plan  # noqa: E402


def _recorded_steps(n_total, every, chunk_steps, max_steps):
    """Global step numbers after which the kernel records, following its rule
    (after each rec_every-th step of a call, counted from the call's start)."""
    done, recorded, calls = 0, [], []
    while done < n_total:
        n, rec_every = chunk_plan(done, n_total, every, chunk_steps, max_steps)
        assert 1 <= n <= max_steps
        calls.append(n)
        recorded += [done + k for k in range(1, n + 1) if k % rec_every == 0]
        done += n
    return recorded, calls


@given(n_total=st.integers(1, 5000), every=st.integers(1, 3000),
       chunk_steps=st.integers(0, 2000), max_steps=st.integers(1, 700))
@hyp_settings(max_examples=300, deadline=None)
def test_chunks_are_bounded_and_keep_the_sampling_grid(n_total, every, chunk_steps, max_steps):
    recorded, calls = _recorded_steps(n_total, every, chunk_steps, max_steps)
    assert sum(calls) == n_total
    assert recorded == list(range(every, n_total + 1, every))


def test_bounded_chunks_record_the_same_run(two_axle):
    """Splitting the calls changes nothing in the results but the rounding
    of each call's start time (t0 + n dt)."""
    args = (two_axle, plain_geometry(), [plain_tables()], 20.0, 10.0, 12.0)
    whole = run(*args, settings(output_every=50))
    split = run(*args, settings(output_every=50, max_chunk_steps=7))
    assert whole.steps == split.steps and whole.t.shape == split.t.shape
    np.testing.assert_allclose(split.t, whole.t, rtol=1e-12)
    np.testing.assert_allclose(split.ws, whole.ws, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(split.wheel, whole.wheel, rtol=1e-6, atol=1e-6)


def test_heartbeat_runs_and_cancel_acts_whatever_the_sampling(two_axle):
    """A 10 us step and one output sample per run (the campaign's case was
    3.6 million steps per compiled call): progress comes chunk after chunk,
    another Python thread keeps running while the kernel integrates (it
    releases the GIL), and a stop request ends the run within seconds."""
    import threading
    import time

    stop, chunks, beats, outcome = threading.Event(), threading.Semaphore(0), [], {}

    def heartbeat():
        while "at" not in outcome:
            beats.append(time.monotonic())
            time.sleep(0.01)

    def integrate():
        try:
            run(two_axle, plain_geometry(), [plain_tables()], 0.05, 10.0, 60.0,
                settings(dt=1e-5, output_every=10_000_000), should_stop=stop.is_set,
                on_progress=lambda f, s: chunks.release())
            outcome["result"] = "finished"
        except Cancelled:
            outcome["result"] = "cancelled"
        outcome["at"] = time.monotonic()

    worker = threading.Thread(target=integrate, daemon=True)
    worker.start()
    assert chunks.acquire(timeout=120), "no chunk finished"
    beat = threading.Thread(target=heartbeat, daemon=True)
    beat.start()
    for _ in range(5):  # five more chunks, with the heartbeat running
        assert chunks.acquire(timeout=30), "a chunk took longer than 30 s"
    requested = time.monotonic()
    stop.set()
    worker.join(timeout=60)
    beat.join(timeout=5)
    assert outcome.get("result") == "cancelled", outcome
    assert outcome["at"] - requested < 5.0
    during = [b for b in beats if b <= requested]
    assert len(during) > 2 and max(np.diff(during)) < 2.0  # the heartbeat never stalled


def test_interval_means_are_the_means_of_every_step_of_the_interval(two_axle):
    """``wheel[..., 3:5]`` of a record sampled every 10 steps is the mean of Y
    and Q over the 10 steps ending at each sample (the record's anti-aliasing,
    issue 8): the same run recorded at every step gives them directly."""
    args = (two_axle, plain_geometry(), [plain_tables()], 20.0, 10.0, 11.0)
    fine = run(*args, settings(output_every=1), initial_lateral=0.003)
    coarse = run(*args, settings(output_every=10), initial_lateral=0.003)
    n = coarse.t.size
    assert n >= 10 and fine.t.size >= 10 * n
    # recorded at every step, an interval mean is the sample itself
    np.testing.assert_allclose(fine.wheel[..., 3:5], fine.wheel[..., 0:2], rtol=1e-12)
    steps = fine.wheel[: 10 * n, ..., 0:2].reshape((n, 10) + fine.wheel.shape[1:3] + (2,))
    np.testing.assert_allclose(coarse.wheel[..., 3:5], steps.mean(axis=1), rtol=1e-6,
                               atol=1e-6)
    # the point samples are the last step of each interval, and they differ
    # from the means where the wheelsets move (the disturbance decays)
    np.testing.assert_allclose(coarse.wheel[..., 0:2], steps[:, -1], rtol=1e-6, atol=1e-6)
    assert np.abs(coarse.wheel[..., 3] - coarse.wheel[..., 0]).max() > 1.0


def test_one_table_is_passed_to_the_kernels_as_a_view_equal_to_the_stack():
    # a single table is not copied (160 MB for the seed-000 route) but the kernels
    # see the same arrays as the padded stack of several tables gives them
    from simcore.dynamics.integrate import _pack_tables
    from tests.dynamics.conftest import plain_tables

    t = plain_tables()
    one, two = _pack_tables([t]), _pack_tables([t, t])
    assert np.shares_memory(one[3], t.fields) and np.shares_memory(one[4], t.part)
    for a, b in zip(one, two):
        if isinstance(a, np.ndarray):
            assert a.dtype == b.dtype and a.flags.c_contiguous
            np.testing.assert_array_equal(a[0], b[0])
            np.testing.assert_array_equal(a[0], b[1])
        else:
            assert a == b
