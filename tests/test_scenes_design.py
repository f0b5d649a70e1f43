"""The design rules of the tracking scenes (``snakelab.tasks.scenes``, thesis §6.4, Figs. 6.13–6.14).

- The two rooms' track turns on arcs no tighter than the radius a follower at the tracking
  controller's 3 m gap with a 1 m turning radius can keep (``follow_radius``), and the shipped
  tracking network alone follows it to the end in the same rooms without obstacles, touching
  no wall.
- The obstacle of the training scenes stands on the pursuit curve of the track (where a
  follower at the 3 m gap cuts the bend), and the tracking network alone runs into it, in both
  mirror images.
- The two rooms' corridor is narrow enough that the tracking network alone scrapes its walls,
  and the hand-wired avoidance network gets through touching nothing in at least 2 of seeds
  0–2, so the scene tests what avoidance adds. An obstacle at position ``"cut"`` stands on the pursuit curve.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.tasks.avoidance import check_scene, evaluate_avoidance
from snakelab.tasks.scenes import (MIN_TURN_RADIUS, TRACKING_GAP, arc_polyline, follow_radius,
                                   obstacle_training, pursuit_curve, two_rooms)
from snakelab.tasks import registry
from snakelab.tasks.common import KeepPace



def _turn_radii(pts: np.ndarray) -> np.ndarray:
    """Radius of the circle through each three consecutive vertices, m (inf on a straight)."""
    a, b, c = pts[:-2], pts[1:-1], pts[2:]
    ab, bc, ca = (np.linalg.norm(b - a, axis=1), np.linalg.norm(c - b, axis=1),
                  np.linalg.norm(a - c, axis=1))
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    with np.errstate(divide="ignore"):
        return np.where(cross > 1e-12, ab * bc * ca / (2 * cross), np.inf)


def test_the_rules_use_the_tracking_controllers_numbers():
    assert TRACKING_GAP == KeepPace().distance_ref
    assert MIN_TURN_RADIUS == 1.0
    assert follow_radius() == pytest.approx(math.sqrt(10.0))
    assert follow_radius(gap=4.0, min_turn_radius=3.0) == pytest.approx(5.0)
    with pytest.raises(ValueError, match="gap"):
        follow_radius(gap=0.0)


def test_arc_polyline_turns_where_it_is_told():
    p = arc_polyline((0, 0), 0.0, [(1.0, 0.0), (2.0, math.pi / 2), (1.0, 0.0), (1.0, -math.pi)])
    # 1 m east, a quarter left on radius 2 to (3, 2) heading north, 1 m north, a half right turn
    assert np.allclose(p[0], (0, 0)) and np.allclose(p[-1], (5.0, 3.0))
    r = _turn_radii(p)
    assert np.nanmin(r) == pytest.approx(1.0, rel=1e-3)
    assert np.max(np.linalg.norm(np.diff(p, axis=0), axis=1)) <= 0.05 + 1e-12


@pytest.mark.parametrize("kw", [{}, {"room": 12.0, "corridor_length": 4.0},
                                {"corridor_width": 3.0, "lane": 0.5}])
def test_two_rooms_track_is_smooth_and_clear(kw):
    w = two_rooms(**kw)
    pts = w.target.path.vertices
    # every turn of the track at least the follow radius (a chord's circle, allow sampling)
    assert _turn_radii(pts).min() >= follow_radius() * (1 - 1e-6)
    # the track's direction changes by at most a few degrees from one vertex to the next
    d = np.diff(pts, axis=0)
    h = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    assert np.max(np.abs(np.diff(h))) < math.radians(2.0)
    # out through one lane, back through the other: from the left room to the right and back
    room = kw.get("room", 10.0)
    x1 = room + kw.get("corridor_length", 6.0)
    assert pts[0, 0] < room and pts[-1, 0] < room and pts[:, 0].max() > x1 + room / 2
    check_scene(w, w.extras["start_pose"])
    check_scene(two_rooms(obstacles=(), **kw), w.extras["start_pose"])


def test_two_rooms_without_obstacles_keeps_its_walls():
    a, b = two_rooms(), two_rooms(obstacles=())
    ga, gb = a.geometry(), b.geometry()
    assert len(gb.segments) == 12 and np.array_equal(ga.segments[:12], gb.segments)  # walls
    assert len(gb.circles) == 0 and len(ga.circles) == 2
    assert len(ga.segments) == 12 + 8                    # two boxes of four sides
    assert np.allclose(a.target.path.vertices, b.target.path.vertices)


def test_two_rooms_refuses_what_does_not_fit():
    with pytest.raises(ValueError, match="loop_radius"):
        two_rooms(room=6.0)                         # a 3.16 m loop in a 6 m room
    with pytest.raises(ValueError, match="obstacle kind"):
        two_rooms(obstacles=[("left", "cone", (0.5, 0.3), 0.05)])
    with pytest.raises(ValueError, match="obstacle room"):
        two_rooms(obstacles=[("hall", "cylinder", (0.5, 0.3), 0.05)])
    with pytest.raises(ValueError, match="lane"):
        two_rooms(lane=2.0)


def test_obstacle_training_cylinder_stands_on_the_pursuit_curve():
    for mirrored in (False, True):
        w = obstacle_training(mirrored=mirrored)
        x, y, r = w.geometry().circles[0]
        cut = pursuit_curve(w.target.path, TRACKING_GAP, t0=10.0, t1=50.0)
        assert np.min(np.hypot(cut[:, 0] - x, cut[:, 1] - y)) < 0.02
        assert np.sign(y) == (-1 if mirrored else 1)          # inside the bend
        check_scene(w, w.extras["start_pose"])


def test_pursuit_curve_of_a_straight_track_trails_at_the_gap():
    from snakelab.tasks.tracks import PolylinePath

    path = PolylinePath([(0, 0), (20, 0)], 0.5)
    cut = pursuit_curve(path, 2.0, t0=4.0, t1=20.0)
    assert np.allclose(cut[:, 1], 0.0)
    assert np.allclose(cut[-1], (8.0, 0.0), atol=1e-6)
    # round a right angle the follower cuts inside, closest to the corner about 0.66 gap
    path = PolylinePath([(0, 0), (10, 0), (10, 20)], 1.0)
    cut = pursuit_curve(path, 3.0, t0=10.0, t1=30.0, dt=0.005)
    assert np.min(np.hypot(cut[:, 0] - 10.0, cut[:, 1])) == pytest.approx(0.663 * 3.0, rel=0.01)


@pytest.mark.slow
def test_tracking_network_alone_follows_the_two_rooms_track():
    """The rule of the track: in the same rooms without obstacles and with a 2.5 m corridor, the
    shipped tracking network alone keeps the target to the end and touches no wall."""
    ev = evaluate_avoidance(registry.load_shipped("tracking", seed=0)[0], None,
                            scene=lambda: two_rooms(obstacles=(), corridor_width=2.5), seed=0)
    assert ev.kept and ev.collisions == 0
    duration = two_rooms().target.path.duration
    assert len(ev.heading_error) * 0.05 >= duration


@pytest.mark.slow
@pytest.mark.parametrize("mirrored", [False, True])
def test_tracking_network_alone_runs_into_the_training_obstacle(mirrored):
    ev = evaluate_avoidance(registry.load_shipped("tracking", seed=0)[0], None,
                            scene=lambda: obstacle_training(mirrored=mirrored), seed=0)
    assert ev.collisions > 0
    ids = {c[2] for c in ev.record.metrics["collision_events"]}
    w = obstacle_training(mirrored=mirrored)
    cyl = [oid for oid, o in enumerate(w.objects) if type(o).__name__ == "Cylinder"]
    assert ids & set(cyl)


@pytest.mark.slow
def test_two_rooms_cut_obstacle_stands_where_the_follower_cuts_the_loop():
    for kw in ({}, {"room": 12.0, "corridor_length": 4.0}):
        w = two_rooms(obstacles=[("right", "cylinder", "cut", 0.05)], **kw)
        x, y, r = w.geometry().circles[0]
        cut = pursuit_curve(w.target.path, TRACKING_GAP)
        assert np.min(np.hypot(cut[:, 0] - x, cut[:, 1] - y)) < 0.02
        room = kw.get("room", 10.0)
        x1 = room + kw.get("corridor_length", 6.0)
        assert x1 < x < x1 + room and r == pytest.approx(0.05 * room)
        # inside the loop: closer to the loop's centre than the track's radius
        assert np.hypot(x - (x1 + room / 2), y) < follow_radius() - r
    with pytest.raises(ValueError, match="'cut'"):
        two_rooms(obstacles=[("right", "cylinder", "middle", 0.05)])


@pytest.mark.slow
def test_tracking_alone_scrapes_the_corridor_and_the_hand_wired_network_does_not():
    from snakelab.tasks.avoidance import hand_wired_network

    w = two_rooms()
    walls = {oid for oid, o in enumerate(w.objects) if type(o).__name__ == "Wall"}

    def scrapes(s):
        ev = evaluate_avoidance(registry.load_shipped("tracking", seed=s)[0], None, seed=s)
        return bool(walls & {c[2] for c in ev.record.metrics["collision_events"]})

    hit = _two_of_three(scrapes)
    assert sum(hit) >= 2, hit
    # turning away as hard as the synapses allow touches nothing in most seeds (seed 0: the tail
    # grazes the corridor's wall once, at 133 s, seeds 1 and 2: nothing), far from the
    # tracking network's scraping
    clean = _two_of_three(lambda s: evaluate_avoidance(
        registry.load_shipped("tracking", seed=s)[0], hand_wired_network(), seed=s).collisions == 0)
    assert sum(clean) >= 2, clean


def _two_of_three(holds) -> list[bool]:
    """``holds(seed)`` for seeds 0, 1, 2 in turn, stopping as soon as "in at least 2 of the 3"
    is decided (two runs agree): the same verdict as all three, one run fewer when they agree."""
    out = []
    for s in (0, 1, 2):
        out.append(bool(holds(s)))
        if out.count(True) >= 2 or out.count(False) >= 2:
            break
    return out


# -- the door-training pair ---------------------------------------------------------------------
def test_door_training_door_begins_where_the_arc_ends_and_mirrors():
    from snakelab.tasks.scenes import CORRIDOR_WIDTH, door_training

    for mirrored in (False, True):
        w = door_training(mirrored=mirrored)
        check_scene(w, w.extras["start_pose"])
        pts, door = w.extras["path_points"], w.extras["door"]
        # the door's centre lies on the track, where the arc has ended (a straight from there)
        k = int(np.argmin(np.hypot(*(pts - door).T)))
        assert np.hypot(*(pts[k] - door)) < 1e-9
        assert np.all(np.isinf(_turn_radii(pts[k:]))) and np.isfinite(_turn_radii(pts[:k])).any()
        assert np.all(_turn_radii(pts) >= follow_radius() - 1e-6)
        # two posts, CORRIDOR_WIDTH apart, on either side of the track
        posts = [o for o in w.objects if type(o).__name__ == "Wall" and not o.closed]
        assert len(posts) == 2
        corners = np.array([p.points[1] for p in posts])
        assert np.hypot(*(corners[0] - corners[1])) == pytest.approx(CORRIDOR_WIDTH)
        assert np.allclose(corners.mean(axis=0), door)
    a, b = door_training(), door_training(mirrored=True)
    assert np.allclose(a.extras["path_points"] * [1, -1], b.extras["path_points"])


def test_corridor_training_is_the_door_extended_by_the_followers_gap_and_body():
    from snakelab.sim2d import SnakeParams
    from snakelab.tasks.scenes import (CORRIDOR_WIDTH, corridor_length, corridor_training,
                                       door_training)

    p = SnakeParams()
    assert corridor_length() == pytest.approx(TRACKING_GAP + p.n_modules * p.module_length)
    assert corridor_length(gap=1.0) == pytest.approx(1.0 + p.n_modules * p.module_length)
    for mirrored in (False, True):
        w, d = corridor_training(mirrored=mirrored), door_training(mirrored=mirrored)
        check_scene(w, w.extras["start_pose"])
        assert w.name == "corridor training" + (" (mirrored)" if mirrored else "")
        assert w.extras["corridor_length"] == pytest.approx(corridor_length())
        assert np.allclose(w.extras["door"], d.extras["door"])       # placed as the door is
        posts = [o for o in w.objects if type(o).__name__ == "Wall" and not o.closed]
        assert len(posts) == 2
        for q in posts:                  # each wall: the wing, then the corridor's side
            side = np.asarray(q.points[2]) - np.asarray(q.points[1])
            assert np.hypot(*side) == pytest.approx(corridor_length())
        corners = np.array([q.points[1] for q in posts])
        assert np.hypot(*(corners[0] - corners[1])) == pytest.approx(CORRIDOR_WIDTH)
        # the target leaves the corridor and runs on 6 m beyond it
        pts = w.extras["path_points"]
        assert np.hypot(*(pts[-1] - w.extras["door"])) == pytest.approx(corridor_length() + 6.0)
    assert corridor_training(length=3.0).extras["corridor_length"] == 3.0


@pytest.mark.parametrize("kw, error", [({"length": 0.0}, ValueError),
                                       ({"length": math.nan}, ValueError),
                                       ({"length": "6"}, TypeError),
                                       ({"speed": -0.1}, ValueError)])
def test_corridor_training_bad_input(kw, error):
    from snakelab.tasks.scenes import corridor_training

    with pytest.raises(error, match=next(iter(kw))):
        corridor_training(**kw)


@pytest.mark.parametrize("kw, error", [({"gap": 0.0}, ValueError), ({"gap": math.inf}, ValueError),
                                       ({"snake": 3}, TypeError)])
def test_corridor_length_bad_input(kw, error):
    from snakelab.tasks.scenes import corridor_length

    with pytest.raises(error, match=next(iter(kw))):
        corridor_length(**kw)


@pytest.mark.parametrize("kw, name", [({"door_width": 0.3}, "door_width"),
                                      ({"turn": -1.0}, "turn"), ({"lead": 0.0}, "lead"),
                                      ({"door_depth": 0.0}, "door_depth")])
def test_door_training_bad_input(kw, name):
    from snakelab.tasks.scenes import door_training

    with pytest.raises(ValueError, match=name):
        door_training(**kw)


@pytest.mark.slow
@pytest.mark.parametrize("mirrored", [False, True])
def test_tracking_network_alone_runs_into_a_door_post(mirrored):
    """The rule of the door pair: the follower that only tracks cuts the bend into a post."""
    from snakelab.tasks.scenes import door_training

    ev = evaluate_avoidance(registry.load_shipped("tracking", seed=0)[0], None,
                            scene=lambda: door_training(mirrored=mirrored), seed=0)
    w = door_training(mirrored=mirrored)
    posts = {oid for oid, o in enumerate(w.objects)
             if type(o).__name__ == "Wall" and not o.closed}
    assert {c[2] for c in ev.record.metrics["collision_events"]} & posts


# -- found by trying unseen cases (issue probe11) -------------------------------------------
@pytest.mark.parametrize("kw", [{"loop_radius": 0.5, "corridor_width": 2.5, "lane": 0.6},
                                {"corridor_width": 9.0, "lane": 4.0}])
def test_two_rooms_refuses_a_lane_wider_than_the_loop_radius(kw):
    """Each value within its documented range, the pair not: was 'math domain error'."""
    with pytest.raises(ValueError, match=r"lane must be in \[0, .*loop_radius"):
        two_rooms(**kw)


@pytest.mark.parametrize("width, lane", [(1.0, 0.1), (1.2, 0.2), (1.4, 0.3), (1.7, 0.45)])
def test_two_rooms_takes_the_lane_at_its_printed_maximum(width, lane):
    """Found by a probe: corridor_width/2 − 0.4 in floats (0.09999999999999998 for 1 m) refused
    lane = 0.1 with "lane must be in [0, 0.1] m, got 0.1"; the lane check takes it now (the
    loop may still not fit such a corridor: then the loop's own message says so)."""
    try:
        two_rooms(corridor_width=width, lane=lane, loop_radius=0.5 + lane)
    except ValueError as exc:
        assert "lane must be in" not in str(exc), exc


@pytest.mark.parametrize("radius", [4.0, 4.5])
def test_two_rooms_refuses_a_loop_that_runs_into_the_corridor_walls(radius):
    """A loop radius that fits the room (≤ room/2 − 0.5) but whose first arc begins inside the
    corridor and crosses its wall (|y| 1.11 m in a 1.8 m corridor at 4.5 m) was built."""
    with pytest.raises(ValueError, match="loop_radius .* corridor_width"):
        two_rooms(loop_radius=radius)
    two_rooms(loop_radius=3.5)                      # |y| ≤ 0.40 m in the corridor: fine


@pytest.mark.parametrize("obstacles, error, name", [
    ((("left", "cylinder", (0.5, 0.0)),), ValueError, "cylinder obstacle"),
    ((("left",),), ValueError, "obstacle must be"),
    ((("left", "box", (0.5, 0.0), (0.1, 0.1)),), ValueError, "box obstacle"),
    ((("left", "box", (0.5, 0.0), 0.1, 0.0),), ValueError, "obstacle size"),
    ((("left", "cylinder", (0.5, 0.0, 1.0), 0.05),), ValueError, "obstacle position"),
    ((("left", "cylinder", (5.0, 3.0), 0.05),), ValueError, "obstacle position"),
    ((("left", "cylinder", (0.5, 0.0), -0.05),), ValueError, "obstacle radius"),
    ((("left", "box", (0.5, 0.0), (0.1, 0.1), math.nan),), ValueError, "obstacle yaw"),
    ("abc", TypeError, "obstacles"), (None, TypeError, "obstacles")])
def test_two_rooms_obstacles_bad_input(obstacles, error, name):
    """Were IndexError, TypeError 'float' object is not subscriptable, unpacking errors, or
    (a position outside [0, 1] × [−0.5, 0.5]) an obstacle silently placed outside its room."""
    with pytest.raises(error, match=name):
        two_rooms(obstacles=obstacles)


def test_pursuit_curve_of_a_target_standing_at_the_start():
    """A target that stands still at t0 gave an all-NaN curve; now the follower starts behind
    it along the way it leaves (or +x if it never moves)."""
    from snakelab.tasks.tracks import ProfiledPath

    later = ProfiledPath([[0.0, 0.0], [10.0, 0.0]], [0.0, 5.0, 6.0], [0.0, 0.0, 0.3])
    c = pursuit_curve(later, t1=30.0)
    assert np.all(np.isfinite(c)) and np.allclose(c[0], [-TRACKING_GAP, 0.0])
    still = ProfiledPath([[0.0, 0.0], [0.0, 1.0]], [0.0], [0.0])
    c = pursuit_curve(still, t1=5.0)
    assert np.all(np.isfinite(c)) and np.allclose(c, [-TRACKING_GAP, 0.0])
    with pytest.raises(TypeError, match="path"):
        pursuit_curve(5)


@pytest.mark.parametrize("moves, error, name", [
    ([(math.nan, 0.0)], ValueError, r"moves\[0\]"), ([(1.0, math.nan)], ValueError, r"moves\[0\]"),
    ([(-3.0, 0.0)], ValueError, r"moves\[0\] length"), ([(0.0, 1.0)], ValueError, "radius"),
    ([(math.inf, 0.0)], ValueError, r"moves\[0\]"), ([(1e9, 0.0)], ValueError, r"moves\[0\]"),
    ([(1.0,)], ValueError, r"moves\[0\]"), ([("a", 0.0)], TypeError, r"moves\[0\]"),
    ([(2.0, 0.0), (1.0, 500.0)], ValueError, r"moves\[1\] turn"), (5, TypeError, "moves")])
def test_arc_polyline_bad_moves(moves, error, name):
    """Were 'cannot convert float NaN to integer', OverflowError, MemoryError, or a silent
    backwards point (negative length) or duplicate vertex (zero radius)."""
    with pytest.raises(error, match=name):
        arc_polyline((0.0, 0.0), 0.0, moves)


@pytest.mark.parametrize("name, kw", [("tracking_arena", {"walls": "no"}),
                                      ("target_training", {"mirrored": "yes"}),
                                      ("obstacle_training", {"mirrored": 1}),
                                      ("door_training", {"mirrored": "x"}),
                                      ("corridor_training", {"mirrored": "x"})])
def test_scene_flags_must_be_bools(name, kw):
    """walls='no' added the walls and mirrored='yes' (or 1) mirrored the scene, silently."""
    from snakelab.tasks import scenes

    with pytest.raises(TypeError, match=f"{next(iter(kw))} must be a bool"):
        getattr(scenes, name)(**kw)


def test_a_cut_obstacle_in_a_room_where_the_follower_cuts_nothing_is_refused():
    """Found by a probe: in the left room the farthest point of the follower's path from the
    track was its own start (the run-in behind the target), inside the snake's body, so the
    scene was refused as the snake starting in the obstacle. The run-in is left out, and a room
    the follower does not cut says so; the right room's cut is where it was."""
    with pytest.raises(ValueError, match="the follower does not cut the track in the left room"):
        two_rooms(obstacles=(("left", "cylinder", "cut", 0.005),))
    w = two_rooms(obstacles=(("right", "cylinder", "cut", 0.005),))
    np.testing.assert_allclose(w.objects[-1].center, (20.980472008217532, -1.3195518732948104))
