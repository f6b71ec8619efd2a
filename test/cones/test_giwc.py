# Copyright 2026 The giwc_planner Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Tests of giwc_planner.cones.giwc against the independent span-form LP of the check.

A stance's cone is right when ``faces @ w_gi <= 0`` holds exactly for the wrenches whose
contact wrench ``w_c = -w_gi`` is a non-negative combination of corner friction-pyramid
forces (the LP, which never sees a face form). Samples are unit contact wrenches, many of
them close to the boundary; those within :data:`BAND` of it (by the LP residual or by the
face margin) are not classified. The LP is solved for every sample whose side of a
threshold the cheaper NNLS distance cannot decide (see :func:`label_residuals`).
"""

import functools
import math
import zlib

from giwc_planner.cones.cache import GiwcCache
from giwc_planner.cones.giwc import compute_giwc, FACE_TOLERANCE, Giwc, RAY_TOLERANCE
from giwc_planner.cones.wrench_cone import compute_surface_face
from giwc_planner.exceptions import ConeError
from giwc_planner.geometry.contact import ContactSurface, make_surface
from giwc_planner.verify.contact_forces import (compute_realizability_residuals,
                                                compute_wrench_generators)
import numpy as np
import pytest
from scipy.optimize import linprog, nnls
import scipy.sparse

SEED = 42
#: Samples per stance compared with the LP.
NUM_SAMPLES = 1500
#: Boundary band: unit wrenches whose face margin or LP residual is below this are skipped.
BAND = 1e-6
#: An LP residual below this counts as realizable (solver noise); between it and BAND, skip.
LP_ZERO = 1e-8
#: Wrenches per block-diagonal LP.
LP_CHUNK = 500
#: Every threshold the tests compare LP residuals with (LP_ZERO, BAND, "near" 1e-2).
LP_THRESHOLDS = (LP_ZERO, BAND, 1e-2)
#: Relative and absolute slack on the NNLS distance's bounds of the L1 residual.
NNLS_SLACK = (1e-3, 1e-12)
GRAVITY = np.array([0.0, 0.0, -9.81])
DEG = math.pi / 180.0


def _foot(center, rpy=(0.0, 0.0, 0.0), **kwargs):
    """Return a 0.24 m x 0.18 m, mu = 0.65 foot (seed Table 1)."""
    return make_surface(center, rpy, **kwargs)


def _hand(center, rpy):
    """Return a 0.1 m x 0.1 m, mu = 0.8 hand contact."""
    return make_surface(center, rpy, length=0.1, width=0.1, mu=0.8)


def _random_stance(index):
    """Return a seeded random stance of two or three arbitrary rectangles."""
    rng = np.random.default_rng([SEED, index])
    surfaces = []
    for _ in range(int(rng.integers(2, 4))):
        surfaces.append(make_surface(
            rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 0.8]),
            rng.uniform([-math.pi, -math.pi / 2, -math.pi], [math.pi, math.pi / 2, math.pi]),
            length=float(rng.uniform(0.05, 0.3)), width=float(rng.uniform(0.05, 0.3)),
            mu=float(rng.uniform(0.3, 1.0)),
            friction_model=str(rng.choice(['outer', 'inner']))))
    return surfaces


def _build_stances():
    """Return the test stances by readable id."""
    stances = {
        'flat_single': lambda: [_foot((0.0, 0.0, 0.0))],
        'flat_double': lambda: [_foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, 0.0))],
        'stairs_double': lambda: [_foot((0.0, 0.1, 0.0)), _foot((0.3, -0.1, 0.15))],
    }
    for angle in (30, 60, 80, 90, 120):
        # Roll by the angle: the normal (0, -sin, cos) tilts towards -y, down past 90 deg.
        stances[f'tilt{angle}_single'] = functools.partial(
            lambda a: [_foot((0.2, 0.4, 0.3), (a * DEG, 0.0, 0.0))], angle)
        stances[f'tilt{angle}_with_flat'] = functools.partial(
            lambda a: [_foot((0.0, -0.1, 0.0)),
                       _foot((0.2, 0.4, 0.3), (a * DEG, 0.0, 0.2))], angle)
    for delta in (1e-8, 1e-6, 1e-4, 1e-2, 0.1):
        for height in (0.0, 0.1):
            stances[f'delta{delta:g}_h{height:g}'] = functools.partial(
                lambda d, h: [_foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, h), (d, 0.0, 0.0))],
                delta, height)
    stances['feet_hand_front_wall'] = lambda: [
        _foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, 0.0)),
        _hand((0.45, 0.2, 1.0), (0.0, -90 * DEG, 0.0))]
    stances['feet_hands_front_walls'] = lambda: [
        _foot((0.0, 0.1, 0.0)), _foot((0.1, -0.1, 0.05)),
        _hand((0.45, 0.25, 1.0), (0.0, -90 * DEG, 0.0)),
        _hand((0.45, -0.25, 1.2), (0.0, -90 * DEG, 0.3))]
    # Opposite side walls squeezed by the hands: force closure, the cone is all of R^6.
    stances['feet_hands_opposite_walls'] = lambda: [
        _foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, 0.0)),
        _hand((0.1, 0.4, 1.0), (90 * DEG, 0.0, 0.0)),
        _hand((0.1, -0.4, 1.0), (-90 * DEG, 0.0, 0.0))]
    for index in range(4):
        stances[f'random{index}'] = functools.partial(_random_stance, index)
    return stances


STANCES = _build_stances()
MULTI = [name for name in STANCES if not name.endswith('_single')]
SINGLE = [name for name in STANCES if name.endswith('_single')]


def _rng(*labels):
    """Return a generator seeded by SEED and the labels, independent of test order."""
    return np.random.default_rng([SEED] + [zlib.crc32(str(label).encode()) for label in labels])


def solve_lp_residuals(span, wrenches):
    """
    Return ``min_{lambda >= 0} ||span lambda - w||_1`` for each row w, in batched LPs.

    The wrenches of a chunk are stacked in one block-diagonal LP (HiGHS); the blocks are
    independent, so each block's optimum is the single-wrench optimum.
    """
    num_generators = span.shape[1]
    block = scipy.sparse.hstack([scipy.sparse.csr_matrix(span), -scipy.sparse.eye(6),
                                 scipy.sparse.eye(6)])
    cost_block = np.concatenate([np.zeros(num_generators), np.ones(12)])
    residuals = []
    for start in range(0, len(wrenches), LP_CHUNK):
        chunk = wrenches[start:start + LP_CHUNK]
        a_eq = scipy.sparse.block_diag([block] * len(chunk), format='csr')
        result = linprog(np.tile(cost_block, len(chunk)), A_eq=a_eq, b_eq=chunk.ravel(),
                         bounds=(0.0, None), method='highs')
        assert result.status == 0, result.message
        slack = result.x.reshape(len(chunk), -1)[:, num_generators:]
        residuals.append(slack.sum(axis=1))
    return np.concatenate(residuals)


def sample_contact_wrenches(surfaces, rng, count=NUM_SAMPLES):
    """
    Return unit contact wrenches (world origin) spread around the stance's cone boundary.

    Four families, in equal parts: combinations of a few generators plus a random
    perturbation of relative size in [1e-5, 1]; points at distance in [1e-5, 0.1] on either
    side of the boundary along its normal at an NNLS projection; contact wrenches of a CoM
    at random positions and accelerations; random directions.
    """
    span = compute_wrench_generators(surfaces)
    unit_span = span / np.linalg.norm(span, axis=0)
    quarter = count // 4
    wrenches = []
    for _ in range(quarter):
        chosen = rng.choice(unit_span.shape[1], size=rng.integers(1, 7), replace=False)
        point = unit_span[:, chosen] @ rng.exponential(size=len(chosen))
        point /= np.linalg.norm(point)
        wrenches.append(point + rng.normal(size=6) * 10.0 ** rng.uniform(-5.0, 0.0))
    for _ in range(quarter):
        direction = rng.normal(size=6)
        weights, _ = nnls(unit_span, direction)
        projection = unit_span @ weights
        outward = direction - projection
        if np.linalg.norm(projection) < 1e-3 or np.linalg.norm(outward) < 1e-3:
            wrenches.append(direction)
            continue
        projection /= np.linalg.norm(projection)
        outward /= np.linalg.norm(outward)
        step = rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-5.0, -1.0)
        wrenches.append(projection + step * outward)
    centroid = np.mean([surface.center for surface in surfaces], axis=0)
    for _ in range(quarter):
        position = centroid + rng.uniform([-0.4, -0.4, 0.2], [0.4, 0.4, 1.0])
        acceleration = rng.normal(0.0, 4.0, 3)
        force = GRAVITY - acceleration  # per kg
        wrenches.append(-np.concatenate([force, np.cross(position, force)]))
    wrenches.extend(rng.normal(size=(count - 3 * quarter, 6)))
    wrenches = np.array(wrenches)
    return wrenches / np.linalg.norm(wrenches, axis=1)[:, None]


def label_residuals(span, wrenches):
    """
    Return labels on the LP residual's side of every threshold, and which are LP residuals.

    The LP residual is the L1 distance ``d1`` of ``w`` to the cone; the NNLS distance is the
    L2 one ``d2``, 20 times cheaper, and ``d2 <= d1 <= sqrt(6) d2``. Where no threshold lies
    in ``[d2, sqrt(6) d2]`` (with :data:`NNLS_SLACK`), ``d2`` is on the same side of every
    threshold as ``d1`` and is returned; everywhere else the LP is solved and its residual
    returned.
    """
    distances = np.array([nnls(span, wrench)[1] for wrench in wrenches])
    relative, absolute = NNLS_SLACK
    low = distances * (1.0 - relative) - absolute
    high = math.sqrt(6.0) * distances * (1.0 + relative) + absolute
    undecided = np.zeros(len(wrenches), dtype=bool)
    for threshold in LP_THRESHOLDS:
        undecided |= (low <= threshold) & (threshold <= high)
    labels = distances.copy()
    if undecided.any():
        labels[undecided] = solve_lp_residuals(span, wrenches[undecided])
    return labels, undecided


@functools.lru_cache(maxsize=None)
def labelled_samples(name):
    """Return (surfaces, unit contact wrenches, residual labels) of a stance, computed once."""
    surfaces = STANCES[name]()
    wrenches = sample_contact_wrenches(surfaces, _rng('samples', name))
    residuals, _ = label_residuals(compute_wrench_generators(surfaces), wrenches)
    return surfaces, wrenches, residuals


@functools.lru_cache(maxsize=None)
def cone_of(name, arithmetic):
    """Return compute_giwc of a stance, or the ConeError it raised, computed once."""
    try:
        return compute_giwc(STANCES[name](), arithmetic)
    except ConeError as err:
        return err


def face_values(cone, wrenches_gi):
    """Return ``max(faces @ w)`` per row of wrenches (-inf when the cone has no face)."""
    if cone.num_rows == 0:
        return np.full(len(wrenches_gi), -np.inf)
    return np.max(wrenches_gi @ cone.faces.T, axis=1)


def compare_with_lp(name, cone):
    """
    Classify a stance's samples by the cone and by the LP, skipping the boundary band.

    Returns
    -------
    dict
        Counts, and indices of unsafe (cone in, LP out) and missed (LP in, cone out) samples.

    """
    _, wrenches, residuals = labelled_samples(name)
    values = face_values(cone, -wrenches)
    clear = (np.abs(values) > BAND) & ((residuals <= LP_ZERO) | (residuals >= BAND))
    cone_in = values < 0.0
    lp_in = residuals <= LP_ZERO
    unsafe = np.nonzero(clear & cone_in & ~lp_in)[0]
    missed = np.nonzero(clear & ~cone_in & lp_in)[0]
    stats = {'samples': len(wrenches), 'classified': int(np.count_nonzero(clear)),
             'lp_in': int(np.count_nonzero(clear & lp_in)),
             'near_boundary': int(np.count_nonzero(clear & (np.abs(values) < 1e-2))),
             'unsafe': unsafe, 'missed': missed, 'values': values, 'residuals': residuals}
    print(f'{name} [{cone.method}]: {stats["classified"]}/{stats["samples"]} classified, '
          f'{stats["lp_in"]} realizable, {stats["near_boundary"]} within 1e-2, '
          f'{len(unsafe)} unsafe, {len(missed)} missed')
    return stats


def _describe(name, stats, indices):
    """Return a failure message naming the first disagreeing samples."""
    _, wrenches, _ = labelled_samples(name)
    lines = [f'{len(indices)} of {stats["classified"]} classified samples disagree']
    for index in indices[:3]:
        lines.append(f'w_c={np.array2string(wrenches[index], precision=17, separator=",")} '
                     f'max(U w_gi)={stats["values"][index]:.3e} '
                     f'lp_residual={stats["residuals"][index]:.3e}')
    return '\n'.join(lines)


def _require_cone(name, arithmetic):
    """Return the cone of a stance, failing the test if it raised."""
    cone = cone_of(name, arithmetic)
    if isinstance(cone, ConeError):
        pytest.fail(f'compute_giwc({name}, {arithmetic!r}) raised ConeError: {cone}')
    return cone


def _transform_stance(surfaces, rotation, translation):
    """Return the stance moved by a rigid motion (rotation, then translation) of the world."""
    return [ContactSurface(center=rotation @ s.center + translation,
                           rotation=rotation @ s.rotation, length=s.length, width=s.width,
                           mu=s.mu, friction_model=s.friction_model, name=s.name)
            for s in surfaces]


def _transform_wrenches(wrenches, rotation, translation):
    """Return ``(R f, R tau + t x R f)`` for each row ``(f, tau)``."""
    forces = wrenches[:, :3] @ rotation.T
    torques = wrenches[:, 3:] @ rotation.T + np.cross(translation, forces)
    return np.hstack([forces, torques])


def _classifications_agree(cone_a, wrenches_a, cone_b, wrenches_b):
    """Return (number compared, number of disagreements) of two cones on paired wrenches."""
    unit_a = wrenches_a / np.linalg.norm(wrenches_a, axis=1)[:, None]
    unit_b = wrenches_b / np.linalg.norm(wrenches_b, axis=1)[:, None]
    values_a = face_values(cone_a, unit_a)
    values_b = face_values(cone_b, unit_b)
    clear = (np.abs(values_a) > BAND) & (np.abs(values_b) > BAND)
    return (int(np.count_nonzero(clear)),
            int(np.count_nonzero((values_a[clear] < 0.0) != (values_b[clear] < 0.0))))


def test_batched_lp_matches_checks_module():
    """The block-diagonal LP gives the residuals of checks.compute_realizability_residuals."""
    surfaces, wrenches, _ = labelled_samples('tilt60_with_flat')
    subset = slice(0, 1500, 15)
    batched = solve_lp_residuals(compute_wrench_generators(surfaces), wrenches[subset])
    reference = compute_realizability_residuals(surfaces, wrenches[subset])
    scale = np.maximum(np.abs(wrenches[subset]).sum(axis=1), 1.0)
    np.testing.assert_allclose(batched / scale, reference, atol=1e-9)
    assert 0 < np.count_nonzero(reference <= LP_ZERO) < len(reference)


def test_labels_are_on_the_lp_side_of_every_threshold():
    """The NNLS-first labels classify every sample against every threshold as the LP does."""
    surfaces, wrenches, _ = labelled_samples('stairs_double')
    span = compute_wrench_generators(surfaces)
    labels, solved = label_residuals(span, wrenches)
    lp = solve_lp_residuals(span, wrenches)
    for threshold in LP_THRESHOLDS:
        assert np.array_equal(labels <= threshold, lp <= threshold), threshold
    assert 0 < np.count_nonzero(solved) < len(lp)  # both kinds of label occur
    np.testing.assert_allclose(labels[solved], lp[solved], rtol=1e-6, atol=1e-12)
    assert np.count_nonzero((lp > LP_ZERO) & (lp < 1e-2)) >= 100  # near the boundary


@pytest.mark.parametrize('arithmetic', ['auto', 'exact'])
@pytest.mark.parametrize('name', list(STANCES))
def test_cone_inside_implies_realizable(name, arithmetic):
    """Every wrench the cone accepts is realizable by vertex forces (LP), off the band."""
    stats = compare_with_lp(name, _require_cone(name, arithmetic))
    assert stats['classified'] >= 0.8 * stats['samples']
    assert len(stats['unsafe']) == 0, _describe(name, stats, stats['unsafe'])


@pytest.mark.parametrize('arithmetic', ['auto', 'exact'])
@pytest.mark.parametrize('name', list(STANCES))
def test_realizable_implies_cone_inside(name, arithmetic):
    """Every wrench realizable by vertex forces (LP) is accepted by the cone, off the band."""
    cone = _require_cone(name, arithmetic)
    stats = compare_with_lp(name, cone)
    assert stats['classified'] >= 0.8 * stats['samples']
    missed = stats['missed']
    if cone.method == 'snapped':
        # A snapped cone is, by design, the cone of a certified smaller stance (its span):
        # it may miss wrenches of the original stance, but none of its own span.
        _, wrenches, _ = labelled_samples(name)
        span = cone.span / np.linalg.norm(cone.span, axis=0)
        missed = [i for i in missed
                  if nnls(span, -wrenches[i] / np.linalg.norm(wrenches[i]))[1] <= 1e-7]
    assert len(missed) == 0, _describe(name, stats, missed)


def test_snapped_cones_lose_little():
    """Snapped cones (tiny orientation gaps) reject realizable wrenches only by < 0.02."""
    snapped = [name for name in STANCES if name.startswith('delta')
               and _require_cone(name, 'auto').method == 'snapped']
    assert 'delta1e-06_h0' in snapped
    for name in snapped:
        stats = compare_with_lp(name, _require_cone(name, 'auto'))
        assert np.all(stats['values'][stats['missed']] < 0.02), name


@pytest.mark.parametrize('name', list(STANCES))
def test_samples_cover_both_sides_near_boundary(name):
    """The samples of each stance contain realizable and unrealizable wrenches near the edge."""
    _, wrenches, residuals = labelled_samples(name)
    if name == 'feet_hands_opposite_walls':
        assert np.all(residuals <= LP_ZERO)  # force closure: everything is realizable
        return
    near_out = (residuals >= BAND) & (residuals < 1e-2)
    assert np.count_nonzero(residuals <= LP_ZERO) >= 100
    assert np.count_nonzero(near_out) >= 50


@pytest.mark.parametrize('name', list(STANCES))
def test_float_arithmetic_is_verified_or_raises(name):
    """compute_giwc(..., 'float') raises ConeError or returns a cone that agrees with the LP."""
    cone = cone_of(name, 'float')
    if isinstance(cone, ConeError):
        assert 'float' in str(cone)
        return
    expected = 'closed_form' if name in SINGLE else \
        'full_space' if name == 'feet_hands_opposite_walls' else 'float'
    assert cone.method == expected
    stats = compare_with_lp(name, cone)
    assert len(stats['unsafe']) == 0, _describe(name, stats, stats['unsafe'])
    assert len(stats['missed']) == 0, _describe(name, stats, stats['missed'])


@pytest.mark.parametrize('arithmetic', ['auto', 'float', 'exact'])
@pytest.mark.parametrize('name', list(STANCES))
def test_returned_cone_has_small_residual(name, arithmetic):
    """Every returned cone has a small face_residual (snapped: its loss) and holds its span."""
    cone = cone_of(name, arithmetic)
    if isinstance(cone, ConeError):
        assert arithmetic == 'float', f'{arithmetic!r} must not raise: {cone}'
        return
    assert isinstance(cone, Giwc)
    assert cone.face_residual <= (2e-2 if cone.method == 'snapped' else FACE_TOLERANCE)
    assert cone.faces.shape == (cone.num_rows, 6)
    assert cone.rows_raw >= cone.num_rows
    if cone.num_rows:
        np.testing.assert_allclose(np.linalg.norm(cone.faces, axis=1), 1.0, atol=1e-12)
        span = cone.span / np.linalg.norm(cone.span, axis=0)
        assert np.max(cone.faces @ span) <= 1e-6, 'Giwc.span does not satisfy Giwc.faces'


@pytest.mark.parametrize('arithmetic', ['auto', 'float', 'exact'])
@pytest.mark.parametrize('name', list(STANCES))
def test_faces_hold_on_vertex_force_generators(name, arithmetic):
    """Every unit vertex-force generator (of the snapped stance if snapped) satisfies U."""
    cone = cone_of(name, arithmetic)
    if isinstance(cone, ConeError):
        assert arithmetic == 'float', f'{arithmetic!r} must not raise: {cone}'
        return
    span = -compute_wrench_generators(STANCES[name]())
    if cone.method == 'snapped':
        span = cone.span  # the certified smaller stance the cone describes
    span = span / np.linalg.norm(span, axis=0)
    if cone.num_rows:
        assert np.max(cone.faces @ span) <= 1e-6, f'method {cone.method}: {cone.notes}'


@pytest.mark.parametrize('name', list(STANCES))
def test_method_is_recorded_and_sensible(name):
    """Auto picks closed_form for one contact; any other method is verified and explained."""
    cone = _require_cone(name, 'auto')
    exact = _require_cone(name, 'exact')
    assert cone.time_s > 0.0 and exact.time_s > 0.0
    if name in SINGLE:
        # The closed form is exact: no double description for any arithmetic.
        assert cone.method == exact.method == 'closed_form' and cone.ray_residual == 0.0
        return
    assert cone.method in ('full_space', 'float', 'snapped', 'exact')
    if cone.method == 'full_space':
        assert cone.num_rows == 0 and cone.ray_residual <= 1e-9
        assert exact.method == 'full_space' and exact.num_rows == 0
        return
    assert exact.method == 'exact' and exact.ray_residual <= RAY_TOLERANCE
    assert exact.face_residual <= FACE_TOLERANCE and exact.faces_checked > 0
    if cone.method == 'float':
        assert cone.notes == ''
        assert cone.face_residual <= FACE_TOLERANCE and cone.ray_residual <= RAY_TOLERANCE
        assert not isinstance(cone_of(name, 'float'), ConeError)
    else:
        assert cone.notes, 'a fallback must say why it was taken'
    if name.startswith('delta1e-06'):
        assert cone.method != 'float' or isinstance(cone_of(name, 'float'), Giwc)


@pytest.mark.parametrize('arithmetic', ['auto', 'float', 'exact'])
@pytest.mark.parametrize('name', SINGLE)
def test_single_contact_equals_closed_form(name, arithmetic):
    """The GIWC of one contact has the rows of the closed-form rectangle face form."""
    cone = cone_of(name, arithmetic)
    if isinstance(cone, ConeError):
        assert arithmetic == 'float'
        return
    (surface,) = STANCES[name]()
    # w_s = (R^T f_c, R^T (tau_c - c x f_c)) with w_c = -w_gi.
    rotation_t = surface.rotation.T
    skew = np.cross(surface.center, np.eye(3)).T  # skew @ f = c x f
    gi_to_surface = np.block([[-rotation_t, np.zeros((3, 3))],
                              [rotation_t @ skew, -rotation_t]])
    expected = compute_surface_face(surface) @ gi_to_surface
    expected /= np.linalg.norm(expected, axis=1)[:, None]
    tolerance = 1e-9 if cone.method in ('closed_form', 'float') else 1e-6
    distance = np.max(np.abs(cone.faces[:, None, :] - expected[None, :, :]), axis=2)
    assert distance.min(axis=1).max() <= tolerance, 'a cone row is not a closed-form row'
    assert distance.min(axis=0).max() <= tolerance, 'a closed-form row is missing'


MOTIONS = {
    'rotate_translate': ((0.3, -0.5, 1.2), (1.0, -2.0, 0.5)),
    'upside_down': ((math.pi, 0.2, 0.0), (0.0, 0.5, -1.0)),
    'origin_shift': ((0.0, 0.0, 0.0), (2.0, -1.5, 0.7)),
}
INVARIANCE_STANCES = ['flat_double', 'stairs_double', 'tilt60_with_flat', 'tilt120_with_flat',
                      'feet_hand_front_wall', 'feet_hands_front_walls', 'random0', 'random1']


@pytest.mark.parametrize('motion', list(MOTIONS))
@pytest.mark.parametrize('name', INVARIANCE_STANCES)
def test_rigid_motion_maps_cone(name, motion):
    """Moving the whole stance maps the cone by the wrench transform of the motion."""
    rpy, translation = MOTIONS[motion]
    rotation = make_surface((0.0, 0.0, 0.0), rpy).rotation
    translation = np.array(translation)
    surfaces, wrenches, _ = labelled_samples(name)
    cone = _require_cone(name, 'auto')
    moved = compute_giwc(_transform_stance(surfaces, rotation, translation))
    assert moved.face_residual <= (2e-2 if moved.method == 'snapped' else FACE_TOLERANCE)
    wrenches_gi = -wrenches
    compared, disagreements = _classifications_agree(
        cone, wrenches_gi, moved, _transform_wrenches(wrenches_gi, rotation, translation))
    assert compared >= 0.8 * len(wrenches)
    assert disagreements == 0, f'{disagreements} of {compared} ({cone.method}, {moved.method})'


@pytest.mark.parametrize('order', ['reversed', 'rotated'])
@pytest.mark.parametrize('name', ['flat_double', 'stairs_double', 'tilt80_with_flat',
                                  'feet_hand_front_wall', 'feet_hands_front_walls', 'random2'])
def test_permuting_contacts_keeps_cone(name, order):
    """The cone does not depend on the order in which the contacts are listed."""
    surfaces, wrenches, _ = labelled_samples(name)
    permuted = surfaces[::-1] if order == 'reversed' else surfaces[1:] + surfaces[:1]
    cone = _require_cone(name, 'auto')
    other = compute_giwc(permuted)
    compared, disagreements = _classifications_agree(cone, -wrenches, other, -wrenches)
    assert compared >= 0.8 * len(wrenches)
    assert disagreements == 0, f'{disagreements} of {compared} ({cone.method}, {other.method})'


def test_static_standing_is_inside_flat_double_support():
    """A CoM at rest above the middle of flat double support is strictly inside the GIWC."""
    cone = _require_cone('flat_double', 'auto')
    position = np.array([0.0, 0.0, 0.8])
    wrench_gi = np.concatenate([GRAVITY, np.cross(position, GRAVITY)])
    assert cone.compute_margin(wrench_gi) > 1e-3
    position = np.array([0.5, 0.0, 0.8])  # CoM beyond the toes
    assert cone.compute_margin(np.concatenate([GRAVITY, np.cross(position, GRAVITY)])) < -1e-3


def test_cache_returns_same_object_in_any_order():
    """The cache returns the identical cone for the same stance in any order and counts."""
    cache = GiwcCache(capacity=4)
    stance = STANCES['feet_hand_front_wall']()
    first = cache.get(stance)
    assert (cache.hits, cache.misses) == (0, 1)
    assert cache.get(stance) is first
    assert cache.get(stance[::-1]) is first
    assert cache.get(STANCES['feet_hand_front_wall']()) is first  # equal, new objects
    assert (cache.hits, cache.misses) == (3, 1)
    other = cache.get(STANCES['flat_double']())
    assert other is not first
    assert (cache.hits, cache.misses) == (3, 2)
    assert len(cache) == 2


def test_cache_evicts_least_recently_used():
    """A full cache drops its least recently used stance and rebuilds it on demand."""
    cache = GiwcCache(capacity=2)
    stances = [STANCES[name]() for name in ('flat_double', 'stairs_double', 'tilt30_single')]
    first = cache.get(stances[0])
    second = cache.get(stances[1])
    assert cache.get(stances[0]) is first  # refresh: stances[1] is now the oldest
    cache.get(stances[2])
    assert len(cache) == 2
    assert cache.get(stances[0]) is first
    lookups = cache.hits + cache.misses + getattr(cache, 'relative_hits', 0)
    hits = cache.hits
    rebuilt = cache.get(stances[1])
    assert rebuilt is not second and cache.hits == hits
    assert cache.hits + cache.misses + getattr(cache, 'relative_hits', 0) == lookups + 1
    np.testing.assert_allclose(rebuilt.faces, second.faces, atol=1e-9)


@pytest.mark.parametrize('motion', list(MOTIONS))
@pytest.mark.parametrize('name', ['flat_double', 'stairs_double', 'tilt60_with_flat',
                                  'feet_hands_front_walls', 'delta1e-06_h0.1'])
def test_cache_moved_stance_agrees_with_lp(name, motion):
    """A cached cone reused for a rigidly moved stance classifies moved wrenches as the LP."""
    rpy, translation = MOTIONS[motion]
    rotation = make_surface((0.0, 0.0, 0.0), rpy).rotation
    translation = np.array(translation)
    surfaces, wrenches, residuals = labelled_samples(name)
    cache = GiwcCache(capacity=4)
    cache.get(surfaces)
    moved = cache.get(_transform_stance(surfaces, rotation, translation))
    assert moved.face_residual <= (2e-2 if moved.method == 'snapped' else FACE_TOLERANCE)
    # Realizability is invariant under the motion, so the LP labels carry over.
    moved_wrenches = _transform_wrenches(-wrenches, rotation, translation)
    values = face_values(moved, moved_wrenches / np.linalg.norm(moved_wrenches, axis=1)[:, None])
    clear = (np.abs(values) > BAND) & ((residuals <= LP_ZERO) | (residuals >= BAND))
    assert np.count_nonzero(clear) >= 0.8 * len(wrenches)
    cone_in, lp_in = values[clear] < 0.0, residuals[clear] <= LP_ZERO
    unsafe = np.count_nonzero(cone_in & ~lp_in)
    assert unsafe == 0, f'{unsafe} unsafe of {np.count_nonzero(clear)} ({moved.method})'
    missed = ~cone_in & lp_in
    if moved.method == 'snapped':
        # Conservative by construction: it may miss wrenches, within the shrink's margin.
        assert np.all(values[clear][missed] < 0.02)
    else:
        assert not np.any(missed), f'{np.count_nonzero(missed)} missed ({moved.method})'


def test_empty_stance_and_bad_arithmetic_raise():
    """An empty stance or an unknown arithmetic raises ConeError."""
    with pytest.raises(ConeError):
        compute_giwc([])
    with pytest.raises(ConeError):
        compute_giwc(STANCES['flat_double'](), 'double')


def test_full_space_bound_holds_for_every_direction():
    """The force-closure bound r / s is at least the NNLS distance of any unit wrench."""
    from giwc_planner.cones.force_closure import compute_full_space_residual
    from giwc_planner.cones.giwc import _compute_conditioned_span
    stance = STANCES['feet_hands_opposite_walls']()
    generators = _compute_conditioned_span(stance)[0]
    bound = compute_full_space_residual(generators)
    assert bound <= 1e-9
    rng = np.random.default_rng(3)
    for direction in rng.normal(size=(50, 6)):
        _, residual = nnls(generators, direction / np.linalg.norm(direction))
        assert residual <= bound + 1e-12
    # Without the hands the cone is pointed (the forces' sum sees every force ahead):
    # not force closure, whatever the bound path.
    feet = _compute_conditioned_span(stance[:2])[0]
    assert compute_full_space_residual(feet) > 1e-9
    # Rank 5, in any orientation (V 1 = 0 exactly, smallest singular value of rounding
    # size): the bound is not used, the fallback says no.
    assert compute_full_space_residual(np.hstack([np.eye(6)[:, :5], -np.eye(6)[:, :5]])) \
        > 1e-9
    for _ in range(5):
        dense = rng.normal(size=(6, 5)) @ rng.normal(size=(5, 8))
        dense /= np.linalg.norm(dense, axis=0)
        assert compute_full_space_residual(np.hstack([dense, -dense])) > 1e-9
