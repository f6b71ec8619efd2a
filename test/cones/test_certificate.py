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
Soundness of the face forms: no returned cone admits a wrench that contact forces cannot make.

Checked against the independent vertex-force span of :mod:`giwc_planner.verify` (which never
sees a face form), at the cone's extreme points, not on random samples (samples miss
slivers): every extreme ray of ``{U w <= 0}`` must be realizable, and every generator of
the true cone must satisfy ``U`` (a snapped cone may cut some off: that is its measured
loss). The dense sweep is the one of the cones issue: two feet ``gap`` radians apart about
four axes, flat or with a step, side by side or one ahead, through ``compute_giwc`` and
through the cache's canonical frame.
"""

import functools
import itertools
import math

import cdd
import cdd.gmp
import flint
from giwc_planner.cones import certificate
from giwc_planner.cones.cache import GiwcCache
from giwc_planner.cones.certificate import CertificateError, certify_face_form
from giwc_planner.cones.double_description import (compute_face_from_span,
                                                   compute_span_from_face, normalize_rows)
from giwc_planner.cones.exact_span import (compute_exact_span, compute_rational_rotation,
                                           ExactSpan)
from giwc_planner.cones.giwc import compute_conditioning, compute_giwc, FACE_TOLERANCE
from giwc_planner.exceptions import ConeError
from giwc_planner.geometry.contact import ContactSurface, make_surface
from giwc_planner.verify.contact_forces import (compute_contact_wrench,
                                                compute_realizability_residual,
                                                compute_realizability_residuals,
                                                compute_wrench_generators)
import numpy as np
import pytest
from scipy.optimize import linprog, nnls

DEG = math.pi / 180.0
#: A ray or wrench is realizable when its unit direction is this close to the true cone.
REALIZABLE = 1e-7
#: A unit ray this close to a true generator needs no NNLS (the distance bounds its own).
NEAR_GENERATOR = 1e-9
#: Largest value of a true facet over the face form (unit box) that counts as 0: HiGHS's
#: feasibility tolerance.
LP_TOLERANCE = 1e-6
#: Largest margin a snapped cone may lose (relative, unit rows and generators).
SNAP_LOSS = 2e-2
GAPS = np.logspace(-8, math.log10(5e-2), 40)
AXES = {'roll': (1.0, 0.0, 0.0), 'pitch': (0.0, 1.0, 0.0), 'yaw': (0.0, 0.0, 1.0),
        'skew': (1.0, 0.7, 0.3)}
HEIGHTS = (0.0, 0.1)
OFFSETS = {'side': (0.0, -0.2), 'ahead': (0.05, -0.2)}


def rotation_about(axis, angle):
    """Return the rotation by ``angle`` [rad] about ``axis`` (Rodrigues)."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    skew = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                     [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * skew + (1.0 - math.cos(angle)) * skew @ skew


def foot_pair(gap, axis, height, offset):
    """Return a flat foot and a second one ``gap`` rad off it about ``axis``."""
    return [ContactSurface([0.0, 0.1, 0.0], np.eye(3), 0.24, 0.18, 0.65),
            ContactSurface([offset[0], 0.1 + offset[1], height], rotation_about(axis, gap),
                           0.24, 0.18, 0.65)]


def true_generators(surfaces):
    """Return the unit GIWC generators of the stance (independent vertex-force span)."""
    span = -compute_wrench_generators(surfaces)
    return span / np.linalg.norm(span, axis=0)


def ray_distances(surfaces, rays):
    """
    Return a bound on the distance of each GIWC ray (columns) to the true cone, unit rays.

    A unit ray within :data:`NEAR_GENERATOR` of a true generator is at most that far from
    the cone (the generator is in it); the others get their NNLS distance.
    """
    generators = true_generators(surfaces)
    rays = rays / np.linalg.norm(rays, axis=0)
    nearest = generators[:, np.argmax(generators.T @ rays, axis=0)]
    distances = np.linalg.norm(rays - nearest, axis=0)
    for index in np.flatnonzero(distances > NEAR_GENERATOR):
        distances[index] = min(distances[index], nnls(generators, rays[:, index])[1])
    return distances


#: Row orders of cddlib's float conversion tried in turn by :func:`extreme_rays`, the
#: cheapest sequence on the sweep: pycddlib's default order, then highest index first, then
#: lowest (5.5 s of conversions against 7.8 s with the rows turned by a fixed random rotation
#: second; 17 face forms left to the exact facets instead of 24).
RAY_ORDERS = (None, cdd.RowOrderType.MAX_INDEX, cdd.RowOrderType.MIN_INDEX)
#: Extreme rays of the face forms met so far (None: no consistent float answer).
_RAYS = {}


def extreme_rays(faces):
    """
    Return the unit extreme rays of ``{faces w <= 0}`` by cddlib in floating point, or None.

    cddlib converts the rows in each order of :data:`RAY_ORDERS` until its answer is
    consistent (every ray satisfies every face, and the rays span R^6); None when none is:
    the caller then checks the cone completely with :func:`exact_facets`. Answers are kept
    per face form: the sweep meets each about 2.5 times (the gaps snapped to one flat pair
    give the same rows).
    """
    key = (faces.shape, faces.tobytes())
    if key in _RAYS:
        return _RAYS[key]
    _RAYS[key] = None
    for row_order in RAY_ORDERS:
        try:
            rays = compute_span_from_face(faces, 'float', row_order)
        except ConeError:
            continue
        if rays.shape[1] < 6 or np.linalg.matrix_rank(rays) < 6:
            continue
        rays = rays / np.linalg.norm(rays, axis=0)
        if np.max(faces @ rays) <= 1e-9:
            _RAYS[key] = rays
            break
    return _RAYS[key]


def facets_outside(faces, facets):
    """
    Return how far ``{faces w <= 0}`` reaches past the worst of ``facets`` (unit rows).

    By Farkas, ``{U w <= 0}`` lies in ``{h w <= 0}`` exactly when ``h`` is a non-negative
    combination of the rows of ``U``; the NNLS residual ``r`` of ``h`` bounds ``h . w`` over
    unit ``w`` with ``U w <= 0``, so it measures how far the face form passes the facet.
    """
    return max(float(nnls(faces.T, facet)[1]) for facet in facets)


def check_cone(surfaces, cone, facets_of=None):
    """
    Check one face form at its extreme points; return (generator residual, worst ray).

    The extreme rays are cddlib's double description of the face rows alone; where that
    is not consistent, the face form is checked against every facet of the true cone
    instead (``facets_of()``, by default :func:`exact_facets` of ``surfaces``), which bounds
    the same distance.
    """
    faces = cone.faces
    generator_residual = float(np.max(faces @ true_generators(surfaces)))
    rays = extreme_rays(faces)
    if rays is None:
        facets = exact_facets(surfaces) if facets_of is None else facets_of()
        return generator_residual, facets_outside(faces, facets)
    return generator_residual, float(np.max(ray_distances(surfaces, rays)))


def sweep_stances():
    """Yield (label, stance) of the dense sweep."""
    for gap in GAPS:
        for axis_name, axis in AXES.items():
            for height in HEIGHTS:
                for offset_name, offset in OFFSETS.items():
                    yield (f'{gap:.1e}/{axis_name}/h{height:g}/{offset_name}',
                           foot_pair(gap, axis, height, offset))


def test_issue_counterexample_is_rejected():
    """The 5 mrad skew pair of the cones issue: its unrealizable wrench is outside the cone."""
    feet = foot_pair(0.005, AXES['skew'], 0.0, (0.05, -0.2))
    position = np.array([0.044, -0.3136, 0.8])
    acceleration = np.array([0.3772, -0.3963, 1.2808])
    mass, gravity = 60.0, np.array([0.0, 0.0, -9.81])
    wrench_contact = compute_contact_wrench(position, acceleration, mass, gravity)
    missing = compute_realizability_residual(feet, wrench_contact)
    assert missing > 0.05, 'the LP says 6.9 % of the body weight is missing'
    for cone in (compute_giwc(feet), GiwcCache().get(feet)):
        value = float(np.max(cone.faces @ -wrench_contact)) / np.linalg.norm(wrench_contact)
        assert value > 1e-3, f'{cone.method} face form accepts an unrealizable wrench'


def test_dense_sweep_has_no_too_permissive_cone():
    """No face form of the sweep admits an unrealizable ray; snapped ones lose little."""
    cache = GiwcCache()
    methods, losses, worst_ray, worst_generator = {}, [], 0.0, 0.0
    failures = []
    for label, feet in sweep_stances():
        # The true facets, where a path needs them, are computed once for both paths.
        facets = functools.lru_cache(maxsize=1)(functools.partial(exact_facets, feet))
        for path, cone in (('compute', compute_giwc(feet)), ('cache', cache.get(feet))):
            generator_residual, ray = check_cone(feet, cone, facets)
            methods[cone.method] = methods.get(cone.method, 0) + 1
            worst_ray = max(worst_ray, ray)
            if ray > REALIZABLE:
                failures.append(f'{label} {path} {cone.method}: a ray {ray:.2e} outside')
            if cone.method == 'snapped':
                losses.append(generator_residual)
                if generator_residual > SNAP_LOSS:
                    failures.append(f'{label} {path}: snap lost {generator_residual:.2e}')
            else:
                worst_generator = max(worst_generator, generator_residual)
                if generator_residual > FACE_TOLERANCE:
                    failures.append(f'{label} {path} {cone.method}: a generator violates the '
                                    f'faces by {generator_residual:.2e}')
    total = sum(methods.values())
    print(f'\ncone sweep: {total} face forms {methods}; worst ray distance {worst_ray:.1e}, '
          f'worst generator residual {worst_generator:.1e}; snapped loss '
          f'{min(losses, default=0):.1e}..{max(losses, default=0):.1e}')
    assert total == 2 * len(GAPS) * len(AXES) * len(HEIGHTS) * len(OFFSETS)
    assert not failures, '\n'.join(failures[:20])
    # Every regime is exercised: snapping below SNAP_ANGLE, float above.
    assert methods.get('snapped', 0) > 0 and methods.get('float', 0) > 0


def exact_facets(surfaces, bits=40):
    """
    Return the true cone's facets by an independent exact double description.

    The vertex-force generators of :mod:`giwc_planner.verify` are rounded column by column
    to ``bits``-bit integers (not the planner's structured rounding) and converted by cddlib
    in GMP rationals.
    """
    span = true_generators(surfaces)
    integers = np.round(span / np.max(np.abs(span), axis=0) * 2.0 ** bits)
    rows = [[0] + [int(v) for v in column] for column in integers.T]
    inequalities = cdd.gmp.copy_inequalities(cdd.gmp.polyhedron_from_matrix(
        cdd.gmp.matrix_from_array(rows, rep_type=cdd.RepType.GENERATOR)))
    return normalize_rows(-np.array([[float(v) for v in row[1:]]
                                     for row in inequalities.array]))


def max_over_face_form(faces, direction):
    """Return max ``direction . w`` over ``{faces w <= 0, |w|_inf <= 1}``."""
    result = linprog(-direction, A_ub=faces, b_ub=np.zeros(len(faces)),
                     bounds=[(-1.0, 1.0)] * 6, method='highs')
    assert result.status == 0, result.message
    return -float(result.fun)


FULL_CHECK = {
    'issue_skew_5mrad': foot_pair(0.005, AXES['skew'], 0.0, (0.05, -0.2)),
    'pitch_1e-2_step': foot_pair(1e-2, AXES['pitch'], 0.1, (0.05, -0.2)),
    'yaw_3e-3_flat': foot_pair(3e-3, AXES['yaw'], 0.0, (0.0, -0.2)),
    'roll_1e-6_step': foot_pair(1e-6, AXES['roll'], 0.1, (0.0, -0.2)),
    'wall_90': [make_surface((0.0, -0.1, 0.0)),
                make_surface((0.2, 0.4, 0.3), (90 * DEG, 0.0, 0.2))],
    'overhang_120': [make_surface((0.0, -0.1, 0.0)),
                     make_surface((0.2, 0.4, 0.3), (120 * DEG, 0.0, 0.2))],
    'feet_hand_wall': [make_surface((0.0, 0.1, 0.0)), make_surface((0.0, -0.1, 0.0)),
                       make_surface((0.45, 0.2, 1.0), (0.0, -90 * DEG, 0.0), length=0.1,
                                    width=0.1, mu=0.8)],
    'feet_hands_walls': [make_surface((0.0, 0.1, 0.0)), make_surface((0.1, -0.1, 0.05)),
                         make_surface((0.45, 0.25, 1.0), (0.0, -90 * DEG, 0.0), length=0.1,
                                      width=0.1, mu=0.8),
                         make_surface((0.45, -0.25, 1.2), (0.0, -90 * DEG, 0.3), length=0.1,
                                      width=0.1, mu=0.8)],
}


@pytest.mark.parametrize('name', list(FULL_CHECK))
def test_face_form_is_inside_every_true_facet(name):
    """Complete check: max of each true facet over {U w <= 0} is 0, for both paths."""
    surfaces = FULL_CHECK[name]
    facets = exact_facets(surfaces)
    for cone in (compute_giwc(surfaces), GiwcCache().get(surfaces)):
        scale = np.max(np.abs(cone.faces), axis=1)  # unit rows already; box is |w|_inf <= 1
        assert np.all(scale > 0.0)
        worst = max(max_over_face_form(cone.faces, facet) for facet in facets)
        assert worst <= LP_TOLERANCE, f'{cone.method}: a face-form point is {worst:.2e} ' \
            'outside a true facet'
        assert facets_outside(cone.faces, facets) <= REALIZABLE
        extreme_rays = compute_span_from_face(cone.faces, 'float')
        residuals = compute_realizability_residuals(surfaces, -extreme_rays.T)
        assert np.max(residuals) <= 10 * REALIZABLE, cone.method


def proved(surfaces):
    """Return the exact span and certificate of a stance's float proposal."""
    centroid, radius = compute_conditioning(surfaces)
    span = compute_exact_span(surfaces, centroid, radius)
    faces = normalize_rows(compute_face_from_span(span.unit, 'float',
                                                  cdd.RowOrderType.MIN_INDEX))
    return span, faces, certify_face_form(faces, span)


@pytest.mark.parametrize('name', ['wall_90', 'feet_hand_wall', 'pitch_1e-2_step'])
def test_every_dropped_face_is_caught(name):
    """Removing any one facet of a proved face form makes the proof fail."""
    span, _, certificate = proved(FULL_CHECK[name])
    faces = certificate.normals
    for index in range(len(faces)):
        with pytest.raises(CertificateError):
            certify_face_form(np.delete(faces, index, axis=0), span)


def test_a_wrong_or_weak_row_is_not_proved():
    """A row some generator violates, or one tight on too few generators, is rejected."""
    span, faces, certificate = proved(FULL_CHECK['wall_90'])
    tilted = faces.copy()
    tilted[0] = normalize_rows(faces[:1] + 1e-3 * faces[1:2])[0]
    with pytest.raises(CertificateError):
        certify_face_form(tilted, span)
    weak = normalize_rows((faces[0] + faces[1])[None])  # valid, but not a facet
    with pytest.raises(CertificateError):
        certify_face_form(np.vstack([faces, weak]), span)
    assert len(certificate.normals) == len(faces)
    assert np.max(certificate.normals @ span.unit) <= 1e-12


def test_a_generator_moved_below_float_resolution_is_caught():
    """
    Moving one exact generator of a 6-generator facet by 1 in one entry breaks the proof.

    The move (about 1e-36 relative) leaves every float unchanged, so only the exact
    incidences can see it: the facet's members no longer span a hyperplane.
    """
    span, faces, certificate = proved(FULL_CHECK['wall_90'])
    facets = np.flatnonzero(certificate.incidence.sum(axis=1) == 6)
    assert len(facets) > 0
    for generator in np.flatnonzero(certificate.incidence[facets[0]]):
        columns = [list(column) for column in span.columns]
        columns[generator][0] += 1
        with pytest.raises(CertificateError):
            certify_face_form(faces, ExactSpan(columns, span.unit, span.scales))


@pytest.mark.parametrize('offset', [0, 1])
def test_a_relation_is_checked_exactly(offset):
    """
    A member is on its face's hyperplane by an integer relation only if it holds exactly.

    ``g_6 = g_1 + g_2 - g_3`` is proved without FLINT; moved by 1 in one entry (far below
    float resolution, the unit columns are unchanged) the face must be rejected.
    """
    rng = np.random.default_rng(3)
    columns = [[int(v) for v in rng.integers(-2 ** 40, 2 ** 40, 6)] for _ in range(5)]
    columns.append([a + b - c for a, b, c in zip(*columns[:3])])
    unit = np.array(columns, dtype=float).T
    unit /= np.linalg.norm(unit, axis=0)
    columns[5][0] += offset
    span = ExactSpan([[flint.fmpz(v) for v in column] for column in columns], unit,
                     [1] * 6)
    faces = np.ones((certificate.RELATION_FACES, 6), dtype=bool)  # enough to try relations
    if offset:
        with pytest.raises(CertificateError):
            certificate._compute_normals(faces, span)
    else:
        normals = certificate._compute_normals(faces, span)[0]
        assert np.max(np.abs(normals @ unit)) < 1e-12


def test_certificate_records_extreme_rays():
    """The extreme generators are those on facets of rank 5, and they are all rays of U."""
    span, _, certificate = proved(FULL_CHECK['feet_hand_wall'])
    extreme = certificate.extreme
    assert 6 <= extreme.sum() < len(extreme)
    rays = compute_span_from_face(certificate.normals, 'float')
    rays /= np.linalg.norm(rays, axis=0)
    # Each ray of the face form is one of the extreme generators, and none is left out.
    match = np.max(rays.T @ span.unit[:, extreme], axis=0)
    assert np.all(match > 1 - 1e-9)
    assert len(rays.T) == extreme.sum()


def test_rational_rotation_is_exactly_orthogonal():
    """The rounded rotation is exactly orthogonal and within 1e-8 of the given one."""
    rotation = rotation_about(AXES['skew'], 0.7)
    matrix, denominator = compute_rational_rotation(rotation)
    product = [[sum(matrix[i][k] * matrix[j][k] for k in range(3)) for j in range(3)]
               for i in range(3)]
    assert product == [[denominator ** 2 if i == j else 0 for j in range(3)]
                       for i in range(3)]
    assert np.max(np.abs(np.array(matrix, dtype=float) / denominator - rotation)) < 1e-8


def test_exact_span_is_the_true_span_rounded():
    """The exact generators are the true unit generators to about 1e-9."""
    surfaces = FULL_CHECK['feet_hands_walls']
    centroid, radius = compute_conditioning(surfaces)
    span = compute_exact_span(surfaces, centroid, radius)
    conditioned = true_generators(surfaces)
    transform = np.eye(6)
    transform[3:, :3] = -np.array([[0.0, -centroid[2], centroid[1]],
                                   [centroid[2], 0.0, -centroid[0]],
                                   [-centroid[1], centroid[0], 0.0]])
    transform[3:] /= radius
    expected = -(transform @ conditioned)
    expected /= np.linalg.norm(expected, axis=0)
    assert np.max(np.abs(span.unit - expected)) < 1e-8
    # The float norms at the common scale (relation guesses only) match the exact columns.
    scaled = [[int(v) * scale for v in column] for column, scale in zip(span.columns,
                                                                        span.scales)]
    exact_norms = [math.sqrt(sum(float(v) ** 2 for v in column)) for column in scaled]
    np.testing.assert_allclose(span.norms, exact_norms, rtol=1e-12)
    np.testing.assert_allclose(certificate._scaled_norms(span), exact_norms, rtol=1e-12)


def test_unprovable_stance_raises_instead_of_returning():
    """Without the exact fallback, a proposal that cannot be proved raises ConeError."""
    feet = foot_pair(1e-6, AXES['roll'], 0.1, (0.0, -0.2))
    with pytest.raises(ConeError):
        compute_giwc(feet, 'float')


def product_cone(*polygons):
    """
    Return the exact span, and unit facet rows, of the cone over a product of polytopes.

    Every face of a product of polygons and segments is a product of their faces, so
    (unlike a stance's cone) no face below the facets need be a simplex: the 2-faces of a
    5-cube are squares.
    """
    return exact_cone([sum((list(point) for point in points), []) + [1]
                       for points in itertools.product(*polygons)])


def exact_cone(columns):
    """Return the exact span of integer columns, and the unit facet rows of their cone."""
    unit = np.array(columns, dtype=float).T
    span = ExactSpan([[flint.fmpz(v) for v in column] for column in columns],
                     unit / np.linalg.norm(unit, axis=0))
    inequalities = cdd.gmp.copy_inequalities(cdd.gmp.polyhedron_from_matrix(
        cdd.gmp.matrix_from_array([[0] + column for column in columns],
                                  rep_type=cdd.RepType.GENERATOR)))
    return span, normalize_rows(-np.array([[float(v) for v in row[1:]]
                                           for row in inequalities.array]))


SEGMENT = [(-1,), (1,)]
PENTAGON = [(2, 0), (1, 2), (-1, 2), (-2, 0), (0, -2)]
SQUARE = [(-1, -1), (1, -1), (1, 1), (-1, 1)]


@pytest.mark.parametrize('polygons', [(SEGMENT,) * 5, (PENTAGON, SQUARE, SEGMENT)],
                         ids=['cube', 'pentagon_square_segment'])
def test_missing_facet_of_a_cone_without_simplex_faces_is_caught(polygons):
    """
    Dropping any facet of a cone whose faces are products (squares down to 2-faces) fails.

    A missing facet then shows only at the last level, where the rays of the 2-faces close
    up each 3-face's polygon: the check must run there too.
    """
    span, faces = product_cone(*polygons)
    assert len(certify_face_form(faces, span).normals) == len(faces)
    for index in range(len(faces)):
        with pytest.raises(CertificateError):
            certify_face_form(np.delete(faces, index, axis=0), span)


def test_missing_facet_of_a_simplicial_cone_is_caught(monkeypatch):
    """
    A cone whose facets are all simplices is proved by its facets' subsets alone.

    Every level of faces is then simplices from the start (the fast path of
    :func:`certificate._prove_complete`): dropping any facet, or tilting any row, must
    still fail.
    """
    rng = np.random.default_rng(7)
    span, faces = exact_cone([[int(v) for v in rng.integers(-1000, 1000, 5)] + [3000]
                              for _ in range(12)])
    proof = certify_face_form(faces, span)
    assert len(proof.normals) == len(faces)
    assert proof.faces_checked == len(faces)  # the facets' level only: all simplices
    assert np.all(proof.incidence.sum(axis=1) == 5)

    def enumerate_facets(*args):
        raise AssertionError('the fast path of a level of simplices was not taken')

    monkeypatch.setattr(certificate, '_enumerate_facets', enumerate_facets)
    certify_face_form(faces, span)
    for index in range(len(faces)):
        with pytest.raises(CertificateError):
            certify_face_form(np.delete(faces, index, axis=0), span)
        tilted = faces.copy()
        tilted[index] = normalize_rows(faces[index:index + 1]
                                       + 1e-3 * faces[index - 1:index or None])[0]
        with pytest.raises(CertificateError):
            certify_face_form(tilted, span)


@pytest.mark.parametrize('dependent_volume', [certificate.DEPENDENT_VOLUME, 0.0])
def test_rank_by_subsets_accepts_only_independent_members(dependent_volume):
    """
    The rank test of at most rank + 1 members tries every subset; it proves only true ranks.

    Five members of rank 4 whose first four are dependent have rank 4 (another subset
    shows it); five of rank 3, and four of rank 3, do not.
    """
    rng = np.random.default_rng(11)
    base = [[int(v) for v in rng.integers(-2 ** 20, 2 ** 20, 6)] for _ in range(4)]
    combined = [a + b - c for a, b, c in zip(*base[:3])]
    columns = base[:3] + [combined, base[3], [2 * a - b for a, b in zip(*base[:2])]]
    unit = np.array(columns, dtype=float).T
    span = ExactSpan([[flint.fmpz(v) for v in column] for column in columns],
                     unit / np.linalg.norm(unit, axis=0))
    members = np.zeros((3, 6), dtype=bool)
    members[0, [0, 1, 2, 3, 4]] = True  # rank 4, the first four dependent
    members[1, [0, 1, 2, 3, 5]] = True  # rank 3
    members[2, [0, 1, 3, 5]] = True  # rank 3
    result, independent = certificate._has_rank(certificate._pack(members), 4, span,
                                                dependent_volume)
    assert list(result) == [True, False, False]
    proved = certificate._unpack(independent, 6)[0]
    assert proved.sum() == 4 and proved[4] and np.all(members[0] | ~proved)
