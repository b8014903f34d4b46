"""Section preprocessing on exact shapes, and the section stack of the sample."""

import numpy as np
import pytest

from MTMWorkbench.core.sections import SectionStack, hull_perimeter, process_section, section_heights
from MTMWorkbench.errors import GeometryError

from conftest import SAMPLE, prepared_body


def ellipse_perimeter(a, b, n=200000):
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    p = np.stack([a * np.cos(t), b * np.sin(t)], axis=1)
    return np.linalg.norm(p - np.roll(p, -1, axis=0), axis=1).sum()


def noisy_ring(radius_of, n=3000, noise=0.5, centre=(0.0, 0.0), seed=1):
    rng = np.random.default_rng(seed)
    t = rng.uniform(-np.pi, np.pi, n)
    r = radius_of(t) + rng.normal(0.0, noise, n)
    return np.stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)], axis=1)


def ellipse_radius(a, b):
    return lambda t: a * b / np.sqrt((b * np.cos(t)) ** 2 + (a * np.sin(t)) ** 2)


def test_ellipse_girth_is_kept_through_noise():
    points = noisy_ring(ellipse_radius(160.0, 110.0), noise=0.7, centre=(0.0, 20.0))
    samples, centre, curve = process_section(points, m=128)
    assert hull_perimeter(curve) == pytest.approx(ellipse_perimeter(160.0, 110.0), abs=2.0)
    assert centre == pytest.approx([0.0, 20.0], abs=0.5)
    radii = np.linalg.norm(samples - centre, axis=1)
    assert np.abs(radii - ellipse_radius(160.0, 110.0)(np.arctan2(*(samples - centre).T[::-1]))).max() < 1.5


def test_a_hole_in_one_flank_is_filled_from_the_other_when_symmetrised():
    # The arm's shadow: no points on the left flank (x < 0) over 50 degrees of the outline.
    # Bridged by a chord, that flank is 13 mm of girth short, and half of it would be
    # averaged into the right; filled from the right's mirror image, the girth is whole.
    points = noisy_ring(ellipse_radius(160.0, 110.0), noise=0.5, seed=3)
    angle = np.degrees(np.arctan2(points[:, 1], points[:, 0]))
    holed = points[np.abs(angle - 180.0 * np.sign(angle)) > 25.0]  # a hole round -x
    full = ellipse_perimeter(160.0, 110.0)
    _, _, symmetric = process_section(holed, m=128, mirror_within=(1000.0, 1000.0))
    assert hull_perimeter(symmetric) == pytest.approx(full, abs=2.0)
    for bridged in (process_section(holed, m=128, symmetrise=False, mirror_within=(1000.0, 1000.0)),
                    process_section(holed, m=128)):  # not symmetrised, or no limits given
        assert hull_perimeter(bridged[2]) < full - 6.0  # the chord across the hole
    # the mirror image beyond the left's limit (an arm cut at |x| 150) is not used
    _, _, limited = process_section(holed, m=128, mirror_within=(1000.0, 150.0))
    assert hull_perimeter(limited) < full - 6.0


def test_a_hole_wider_than_a_bridge_on_one_side_closes_from_the_mirror():
    # A hole 60 mm across one side of a man's neck: 130 degrees of its outline unseen,
    # past what a bridge may span, but seen on the other side.
    from MTMWorkbench.core.sections import MAX_UNSEEN_DEGREES

    points = noisy_ring(ellipse_radius(60.0, 55.0), noise=0.5, seed=4)
    angle = np.degrees(np.arctan2(points[:, 1], points[:, 0]))
    holed = points[np.abs(angle - 20.0) > 65.0]  # unseen from -45 to 85 degrees (the right front)
    assert MAX_UNSEEN_DEGREES < 130.0
    _, _, curve = process_section(holed, m=64, mirror_within=(1000.0, 1000.0))
    assert hull_perimeter(curve) == pytest.approx(ellipse_perimeter(60.0, 55.0), abs=1.5)
    with pytest.raises(GeometryError, match="too few points"):
        process_section(holed, m=64)  # no mirror: too wide to bridge
    with pytest.raises(GeometryError, match="too few points"):
        process_section(holed, m=64, symmetrise=False, mirror_within=(1000.0, 1000.0))


def test_mirror_limits_follow_the_arm_cut_below_the_armpits_and_the_armscye_plane_above():
    from MTMWorkbench.core.sections import mirror_limits

    slicer = type("Slicer", (), {"sampling": type("Sampling", (), {"gap": 5.0})()})()
    levels = _Levels()
    levels.armpit = {"right": np.array([160.0, 0.0, 1200.0]), "left": np.array([-150.0, 0.0, 1200.0])}
    assert mirror_limits(slicer, levels, 1000.0) == pytest.approx((1e9 - 5.0, 1e9 - 5.0))
    # the plane through armpit (160 | 150, 1200) and shoulder point (200, 1350) on each side
    assert mirror_limits(slicer, levels, 1275.0) == pytest.approx((180.0 - 5.0, 175.0 - 5.0))
    assert mirror_limits(slicer, levels, 1500.0) == pytest.approx((240.0 - 5.0, 250.0 - 5.0))


def rounded_rectangle(half_x, half_y, corner, n=4000, noise=0.5, seed=2):
    """Noisy points on a rounded rectangle about the origin (a section with a flat back)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n, endpoint=False)
    straight_x, straight_y = half_x - corner, half_y - corner
    arc = 0.5 * np.pi * corner
    lengths = np.array([2 * straight_x, arc, 2 * straight_y, arc] * 2)
    s = t * lengths.sum()
    points = []
    for d in s:
        for k, length in enumerate(lengths):
            if d <= length or k == 7:
                break
            d -= length
        quarter = k // 2  # 0: back, 1: right, 2: front, 3: left, each followed by its corner
        rotation = np.array([[np.cos(quarter * np.pi / 2), -np.sin(quarter * np.pi / 2)],
                             [np.sin(quarter * np.pi / 2), np.cos(quarter * np.pi / 2)]])
        extent = (straight_x, straight_y)[quarter % 2]
        across = (half_y, half_x)[quarter % 2]
        if k % 2 == 0:  # a straight side, on y = -across before the rotation
            local = np.array([-extent + d, -across])
        else:  # its corner
            angle = -0.5 * np.pi + d / corner
            local = np.array([extent, -(across - corner)]) + corner * np.array([np.cos(angle), np.sin(angle)])
        points.append(rotation @ local)
    points = np.array(points)
    return points + rng.normal(0.0, noise, points.shape)


def test_a_hole_across_a_flat_back_is_bridged_flat_and_one_across_a_round_flank_round():
    """A scanner's hole over a flat or hollow stretch (a slim woman's buttocks) is bridged
    along the outline, not by radii interpolated about the centre, which bulge out by the
    sagitta of an arc about it (here 12 mm: the back's prominence, which sets the hip level,
    would move by that). Across a round flank the bridge still follows the round."""
    points = rounded_rectangle(150.0, 100.0, 60.0)
    holed = points[~((np.abs(points[:, 0]) < 50.0) & (points[:, 1] < 0.0))]
    for mirror in (None, (1000.0, 1000.0)):
        _, _, curve = process_section(holed, m=128, convex_hull=False, mirror_within=mirror)
        assert curve[:, 1].min() == pytest.approx(-100.0, abs=1.5)
        assert hull_perimeter(curve) == pytest.approx(hull_perimeter(process_section(points, m=128)[2]), abs=2.0)
    circle = noisy_ring(lambda t: np.full_like(t, 120.0), noise=0.3)
    angle = np.degrees(np.arctan2(circle[:, 1], circle[:, 0]))
    _, _, curve = process_section(circle[np.abs(angle + 90.0) > 25.0], m=128, convex_hull=False)
    assert np.linalg.norm(curve, axis=1) == pytest.approx(120.0, abs=1.5)


def test_samples_start_at_the_back_centre_at_uniform_angles():
    points = noisy_ring(ellipse_radius(150.0, 100.0), centre=(0.0, -5.0))
    samples, centre, _ = process_section(points, m=64)
    assert samples.shape == (64, 2)
    offsets = samples - centre
    angles = np.unwrap(np.arctan2(offsets[:, 1], offsets[:, 0]))
    assert angles[0] == pytest.approx(-np.pi / 2.0)
    assert np.allclose(np.diff(angles), 2.0 * np.pi / 64.0, atol=1e-9)
    assert samples[0, 0] == 0.0 and samples[32, 0] == 0.0  # back and front centre on the plane
    assert samples[0, 1] < centre[1] < samples[32, 1]


def test_symmetrised_section_mirrors_exactly():
    lopsided = lambda t: 120.0 + 25.0 * np.cos(t) + 10.0 * np.sin(2.0 * t)  # noqa: E731
    points = noisy_ring(lopsided, centre=(12.0, 0.0))
    samples, _, _ = process_section(points, m=128)
    mirrored = np.roll(samples[::-1], 1, axis=0) * np.array([-1.0, 1.0])  # sample k <-> M - k
    assert np.allclose(samples, mirrored, atol=1e-9)


def test_convex_hull_bridges_a_hollow_like_a_tape_measure():
    # A section with two bumps in front (a bust) and a hollow between them.
    bust = lambda t: (130.0 + 30.0 * np.exp(-((t - 1.2) ** 2) / 0.08)  # noqa: E731
                      + 30.0 * np.exp(-((t - 1.94) ** 2) / 0.08))
    points = noisy_ring(bust, noise=0.3)
    hulled, centre, curve = process_section(points, m=180, symmetrise=False)
    raw, _, _ = process_section(points, m=180, symmetrise=False, convex_hull=False)
    radial_hull = np.linalg.norm(hulled - centre, axis=1)
    radial_raw = np.linalg.norm(raw - centre, axis=1)
    assert (radial_hull >= radial_raw - 1e-6).all()
    assert radial_hull.max() - radial_raw.max() < 0.5  # the bumps themselves stay
    polygon = np.vstack([hulled, hulled[:1]])
    cross = np.cross(np.diff(polygon, axis=0)[:-1], np.diff(polygon, axis=0)[1:])
    assert (cross > -1e-6).all()  # convex, counter-clockwise


def test_too_few_points_is_an_error():
    with pytest.raises(GeometryError, match="too few points"):
        process_section(np.random.default_rng(0).normal(size=(10, 2)))


def test_heights_include_both_ends_and_the_key_levels():
    heights = section_heights(800.0, 1400.0, 10.0)
    assert heights[0] == 800.0 and heights[-1] == 1400.0
    assert np.allclose(np.diff(heights), 10.0)
    assert np.diff(section_heights(800.0, 1403.0, 10.0)).max() < 10.1
    keyed = section_heights(800.0, 1400.0, 10.0, keys=[1033.3, 1236.0, 1237.0, 1399.0, 700.0])
    assert 1033.3 in keyed and 1236.0 in keyed
    assert np.diff(keyed).min() >= 5.0 and np.diff(keyed).max() <= 15.0
    assert keyed[0] == 800.0 and keyed[-1] == 1400.0


@pytest.fixture(scope="module")
def stack():
    from MTMWorkbench.core.sections import torso_sections

    return torso_sections(prepared_body(SAMPLE), spacing=10.0, samples=128)


def test_sample_stack_spans_hip_to_neck(stack):
    body = prepared_body(SAMPLE)
    from MTMWorkbench.core.measurements import measure

    assert stack.points.shape == (stack.n_sections, 128, 3)
    assert stack.heights[0] == pytest.approx(measure(body).hip_height)
    assert stack.heights[-1] == pytest.approx(body.levels.neck_top_z)
    assert stack.heights[-1] > max(p[2] for p in body.levels.side_neck.values())
    steps = np.diff(stack.heights)
    assert steps.min() >= 5.0 and steps.max() <= 15.0
    assert np.mean(steps) == pytest.approx(10.0, abs=0.5)
    # The levels where the section shape changes fastest are sections themselves (of two
    # keys closer than half the spacing, one).
    m = measure(body)
    keys = np.array([m.waist_height, m.bust_height] + [p[2] for p in body.levels.armpit.values()])
    exact = np.min(np.abs(stack.heights[:, None] - keys[None, :]), axis=0) < 1e-9
    for key in keys:
        assert exact[np.abs(keys - key) < stack.spacing / 2].any(), key
    assert np.isfinite(stack.points).all()
    # Every section is symmetric about x = 0 and convex.
    mirrored = np.roll(stack.points[:, ::-1], 1, axis=1) * np.array([-1.0, 1.0, 1.0])
    assert np.allclose(stack.points, mirrored, atol=1e-9)


def test_arms_are_cut_off_the_shoulder_sections(stack):
    body = prepared_body(SAMPLE)
    half_width = np.abs(stack.points[:, :, 0]).max(axis=1)
    shoulder_x = max(abs(p[0]) for p in body.levels.shoulder.values())
    assert half_width.max() < shoulder_x + 5.0
    # Above the armpits the width shrinks towards the neck: the shoulder slope.
    above = stack.heights > body.levels.shoulder["right"][2]
    assert np.all(np.diff(half_width[above]) < 1.0)


def test_stack_json_round_trip(stack, tmp_path):
    path = tmp_path / "stack.json"
    stack.save(path)
    again = SectionStack.load(path)
    assert np.array_equal(again.points, stack.points)
    assert np.array_equal(again.heights, stack.heights)
    assert np.allclose(again.frame.to_body, stack.frame.to_body)
    assert again.levels.armpit["left"] == pytest.approx(stack.levels.armpit["left"])


def test_a_section_above_the_shoulders_is_held_inside_the_one_below_along_its_own_rays():
    from MTMWorkbench.core.sections import _taper_above

    angles = np.linspace(-np.pi, np.pi, 64, endpoint=False)
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    below = 50.0 * ring
    # The upper section's centre sits 15 mm forward (a bump in front) and it reaches out
    # past the one below only at its front; its back lies inside and must not move.
    centre = np.array([0.0, 15.0])
    upper = centre + 45.0 * ring
    points = np.stack([np.column_stack([below, np.full(64, 100.0)]), np.column_stack([upper, np.full(64, 110.0)])])
    centres = np.array([[0.0, 0.0, 100.0], [0.0, 15.0, 110.0]])
    kept = points.copy()
    _taper_above(kept, centres, level=105.0)
    radius = np.linalg.norm(kept[1, :, :2], axis=1)
    assert radius.max() <= 50.0 + 1e-6  # inside the circle below (its polygon, to 0.2 %)
    outside = np.linalg.norm(upper, axis=1) > 50.0
    assert outside.any() and not outside.all()
    assert np.allclose(kept[1, ~outside, :2], upper[~outside])  # the back is where it was
    direction = upper - centre
    moved = kept[1, :, :2] - centre
    cross = direction[:, 0] * moved[:, 1] - direction[:, 1] * moved[:, 0]
    assert np.abs(cross).max() < 1e-9  # each sample stayed on its own ray
    assert np.allclose(kept[0], points[0])


def test_ray_exits_measure_the_distance_to_a_polygon_edge():
    from MTMWorkbench.core.sections import _ray_exits

    square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    rays = np.array([[1.0, 0.0], [0.0, 1.0], [np.sqrt(0.5), np.sqrt(0.5)]])
    assert _ray_exits(np.zeros(2), rays, square) == pytest.approx([1.0, 1.0, np.sqrt(2.0)])
    assert _ray_exits(np.array([0.5, 0.0]), rays, square) == pytest.approx([0.5, 1.0, np.sqrt(0.5)])
    assert np.isinf(_ray_exits(np.array([5.0, 0.0]), rays, square)).all()


def test_a_neck_hole_is_filled_from_below_no_wider_than_the_neck():
    """Above the shoulders a slab's unseen stretch takes the points of a slab below that
    sees it, held within the slab's own farthest point: the shoulders below (twice as
    wide here) must not widen the neck's section."""
    from MTMWorkbench.core.sections import _fill_unseen

    angles = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    seen = np.abs(angles - 0.5) > 0.6  # a 70-degree hole on the right front
    neck = np.column_stack([60.0 * ring[seen], np.full(seen.sum(), 200.0)])
    shoulders = np.column_stack([120.0 * ring, np.full(len(ring), 190.0)])

    def below(height):
        return shoulders if height < 200.0 else np.zeros((0, 3))

    held = _fill_unseen(neck, below, 200.0, 10.0, narrowing=True)
    lent = held[len(neck):]
    assert len(lent) > 0 and np.all(lent[:, 2] == 200.0)
    # (held about the seen points' box centre, 0.3 mm off the circle's by the hole)
    assert np.linalg.norm(lent[:, :2], axis=1) == pytest.approx(np.full(len(lent), 60.0), abs=0.5)
    loose = _fill_unseen(neck, below, 200.0, 10.0)  # below the shoulders the torso may widen
    assert np.linalg.norm(loose[len(neck):, :2], axis=1).max() == pytest.approx(120.0)


class _RingSlicer:
    """A torso of elliptic rings (150 x 100 mm) at every height, one of them with a hole."""

    def __init__(self, hole_height, hole_degrees):
        self.sampling = type("Sampling", (), {"slab_half": 2.0})()
        self.hole_height, self.hole = hole_height, np.radians(hole_degrees)

    def slab(self, height, half=None):
        t = np.linspace(-np.pi, np.pi, 720, endpoint=False)
        if abs(height - self.hole_height) < 1e-9:
            t = t[np.abs(t - 1.0) > self.hole / 2]  # unseen on the right front
        return np.column_stack([150.0 * np.cos(t), 100.0 * np.sin(t), np.full(len(t), height)])


class _Levels:
    crotch_z, armpit_z = 700.0, 1200.0
    armpit = {"right": np.array([160.0, 0.0, 1200.0]), "left": np.array([-160.0, 0.0, 1200.0])}
    shoulder = {"right": np.array([200.0, 0.0, 1350.0]), "left": np.array([-200.0, 0.0, 1350.0])}

    def arm_cut_x(self, side, height):
        return 1e9  # no arms


def test_a_hole_too_wide_to_bridge_below_the_armpits_borrows_from_the_slabs_beside_it():
    from MTMWorkbench.core.sections import MAX_UNSEEN_DEGREES, torso_slab

    bridged = torso_slab(_RingSlicer(900.0, MAX_UNSEEN_DEGREES - 30), _Levels(), 900.0)
    assert len(bridged) < 720  # a hole a tape bridges: left as it is
    filled = torso_slab(_RingSlicer(900.0, MAX_UNSEEN_DEGREES + 30), _Levels(), 900.0)
    assert len(filled) > len(_RingSlicer(900.0, MAX_UNSEEN_DEGREES + 30).slab(900.0))
    assert np.all(filled[:, 2] == 900.0)
    _, _, curve = process_section(filled[:, :2], m=64, convex_hull=False)
    assert hull_perimeter(curve) == pytest.approx(ellipse_perimeter(150.0, 100.0), rel=2e-3)
