"""Experiment 4 of issue 16: the cup-filling scene (hmmotion.sim.cups) and the experiment
(hmmotion.experiments.cup_filling) of seed 002 sec. 4.3.2."""

import numpy as np
import pytest

from hmmotion import InvalidArgumentError

pytest.importorskip("mujoco")

from hmmotion.sim import rendering_available  # noqa: E402
from hmmotion.sim.cups import Cup, CupWorld, PourSettings, invariant_features  # noqa: E402

needs_gl = pytest.mark.skipif(not rendering_available()[0], reason=rendering_available()[1])


def test_the_interior_of_upright_and_turned_over_cups_by_hand():
    up = Cup("up", "round", radius=0.05, height=0.08, xy=(0.5, 0.0), wall=0.005)
    down = Cup("down", "square", radius=0.04, height=0.08, xy=(0.5, 0.3), upside_down=True, wall=0.005)
    plate = Cup("plate", "plate", radius=0.08, xy=(0.5, -0.3))
    w = CupWorld([up, down, plate])
    pts = np.array([[0.5, 0.0, 0.04], [0.5, 0.044, 0.04], [0.5, 0.046, 0.04], [0.5, 0.0, 0.085], [0.5, 0.0, 0.003]])
    assert w.inside("up", pts).tolist() == [True, True, False, False, False]
    # the turned-over box: its hollow is under its floor, which is now at 0.075-0.08 m; a square's corners count
    pts = np.array([[0.5, 0.3, 0.04], [0.534, 0.334, 0.04], [0.5, 0.3, 0.09], [0.5, 0.3, 0.078]])
    assert w.inside("down", pts).tolist() == [True, True, False, False]
    assert not w.inside("plate", np.array([[0.5, -0.3, 0.005]])).any()
    assert up.affords_filling and not down.affords_filling and not plate.affords_filling
    assert not Cup("lid", "round", lid=True).affords_filling


def test_bad_cups_and_pours_give_typed_errors():
    with pytest.raises(InvalidArgumentError, match="shape"):
        Cup("a", "cone")
    with pytest.raises(InvalidArgumentError, match="radius"):
        Cup("a", "round", radius=0.0)
    with pytest.raises(InvalidArgumentError, match="wall"):
        Cup("a", "round", radius=0.01, wall=0.006)
    with pytest.raises(InvalidArgumentError, match="cups"):
        CupWorld([Cup("a", "round"), Cup("a", "square")])
    with pytest.raises(InvalidArgumentError, match="settings.n_spheres"):
        CupWorld([Cup("a", "round")], PourSettings(n_spheres=40))
    with pytest.raises(InvalidArgumentError, match="settings.timestep"):
        CupWorld([Cup("a", "round")], PourSettings(timestep=0.0))
    w = CupWorld([Cup("a", "round")])
    with pytest.raises(InvalidArgumentError, match="name"):
        w.pour("b")
    with pytest.raises(InvalidArgumentError, match="roll_time"):
        w.pour("a", roll_time=0.0)


@needs_gl
def test_features_from_the_renders_tell_open_from_closed():
    cups = [
        Cup("open", "round", rgba=(0.85, 0.15, 0.15, 1), xy=(0.5, 0.0)),
        Cup("over", "round", rgba=(0.85, 0.15, 0.15, 1), xy=(0.5, 0.0), upside_down=True),
        Cup("lid", "tapered", rgba=(0.15, 0.3, 0.85, 1), xy=(0.5, 0.0), lid=True),
        Cup("plate", "plate", radius=0.08, rgba=(0.2, 0.7, 0.25, 1), xy=(0.5, 0.0)),
        Cup("tall", "square", height=0.13, rgba=(0.2, 0.7, 0.25, 1), xy=(0.5, 0.0)),
    ]
    f = {}
    for c in cups:  # one world per cup, as the experiment measures them
        w = CupWorld([c])
        f[c.name] = invariant_features(w.views(c.name))
        w.close()
    assert f["open"]["opening"][0] > 0.8 and f["tall"]["opening"][0] > 0.8
    for n in ("over", "lid", "plate"):
        assert f[n]["opening"][0] < 0.1, n
    # red: hue 0, the vector along +x; blue: hue ~ 0.63, third quadrant
    assert f["open"]["colour"][0] > 0.5 and abs(f["open"]["colour"][1]) < 0.1
    assert f["lid"]["colour"][0] < 0 and f["lid"]["colour"][1] < 0
    assert f["plate"]["aspect"][0] < 0.1 < f["open"]["aspect"][0] < f["tall"]["aspect"][0]
    with pytest.raises(InvalidArgumentError, match="visible"):
        invariant_features({**f, "side_mask": np.zeros((8, 8), bool), "top_mask": np.zeros((8, 8), bool)})


def test_a_pour_fills_an_open_cup_and_not_a_turned_over_one():
    s = PourSettings()
    w = CupWorld([Cup("open", "round", xy=(0.55, 0.0)), Cup("over", "round", xy=(0.55, 0.25), upside_down=True)], s)
    r = w.pour("open")
    assert r.ik_ok
    assert r.t[0] == 0.0 and np.all(np.diff(r.t) > 0) and len(r.t) == len(r.fill)
    assert r.fill[0] == 0.0 and r.fill[-1] >= 0.4
    r = w.pour("over")
    assert r.ik_ok and r.fill.max() == 0.0
    # poured 12 cm beside the open cup: nothing lands in it
    r = w.pour("open", offset=(0.0, 0.12))
    assert r.fill[-1] < 0.2


@needs_gl
def test_the_quick_experiment_writes_its_report_and_meets_the_targets(tmp_path):
    from hmmotion.experiments import EXPERIMENTS, cup_filling

    assert "cup-filling" in EXPERIMENTS
    assert cup_filling.main(["--out", str(tmp_path), "--quick"]) == 0
    text = (tmp_path / "cup_filling.md").read_text()
    assert "afford_A right" in text and "R_n" in text
    for name in ("scene", "courses", "decisions", "features"):
        assert (tmp_path / "cup_filling_figures" / f"cup_filling_{name}.png").stat().st_size > 10_000
    # the summary rows: the widened reading reaches the target on the quick set
    row = next(line for line in text.splitlines() if line.startswith("| widened"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert float(cells[2].split("%")[0]) >= 95.0 and float(cells[3].split("%")[0]) >= 95.0


def test_added_bodies_have_their_centre_of_mass_at_their_origin():
    # explicitinertial without ipos put it at the body's creation offset, 1 m away (docs/notes/affordance.md)
    w = CupWorld([Cup("a", "round")])
    m = w.scene.model
    ids = list(w._sphere_body) + [w._container]
    np.testing.assert_array_equal(m.body_ipos[ids], 0.0)
