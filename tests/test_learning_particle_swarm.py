"""Particle swarm optimisation (TCST 2023 §VI): bounds, determinism, BMArm budget, resume, inertia, inf."""

import json
import math

import numpy as np
import pytest

from drake_cable.learning.optimizer import Optimizer
from drake_cable.learning.optimizers import optimizer_from_state
from drake_cable.learning.particle_swarm import ParticleSwarm

LOWER = np.array([-2.0, -1.0, 0.0])
UPPER = np.array([2.0, 3.0, 1.0])
BMARM_LOWER = [-2.0, -2.0, -2.0, -2.0, math.log(1e-7), math.log(0.1)]
BMARM_UPPER = [2.0, 2.0, 2.0, 2.0, math.log(1e-5), math.log(10.0)]


def bowl(theta):
    return float(np.sum((theta - np.array([0.5, 1.2, 0.3])) ** 2))


def run(opt, objective):
    """ask → evaluate → tell until done; returns the asks of every iteration."""
    asks = []
    while not opt.done:
        candidates = opt.ask()
        asks.append(candidates)
        opt.tell(candidates, [objective(c) for c in candidates])
    return asks


def same_asks(a, b):
    return len(a) == len(b) and all(
        len(x) == len(y) and all(np.array_equal(p, q) for p, q in zip(x, y)) for x, y in zip(a, b)
    )


def test_is_an_optimizer():
    assert issubclass(ParticleSwarm, Optimizer)
    opt = ParticleSwarm(LOWER, UPPER, particles=4)
    assert opt.dimension == 3 and opt.evaluations_per_iteration == 4
    assert opt.iteration == 0 and opt.best_theta is None and opt.best_score == math.inf
    np.testing.assert_array_equal(opt.v_max, [2.0, 2.0, 0.5])
    velocities = opt.velocities
    assert np.all(np.abs(velocities) <= opt.v_max)


def test_positions_stay_in_the_box_and_reach_the_walls():
    opt = ParticleSwarm(LOWER, UPPER, particles=8, iterations=20, seed=3)
    asks = run(opt, lambda t: float(np.sum((t - 10.0) ** 2)))  # minimum far outside the box
    assert len(asks) == 20
    for candidates in asks:
        for c in candidates:
            assert np.all(c >= LOWER) and np.all(c <= UPPER)
    assert np.any([np.array_equal(c, UPPER) for c in asks[-1]])
    np.testing.assert_array_equal(opt.best_theta, UPPER)
    assert np.all(np.abs(opt.velocities) <= opt.v_max)


def test_velocities_are_clamped_to_v_max():
    opt = ParticleSwarm(LOWER, UPPER, particles=6, iterations=10, inertia=1.0, phi_p=4.0, phi_g=4.0, seed=2)
    clamped = False
    while not opt.done:
        candidates = opt.ask()
        opt.tell(candidates, [bowl(c) for c in candidates])
        speed = np.abs(opt.velocities)
        assert np.all(speed <= opt.v_max)
        clamped |= bool(np.any(speed == opt.v_max))
    assert clamped


def test_same_seed_is_bit_identical_and_different_seed_differs():
    a, b = ParticleSwarm(LOWER, UPPER, seed=7), ParticleSwarm(LOWER, UPPER, seed=7)
    asks_a, asks_b = run(a, bowl), run(b, bowl)
    assert same_asks(asks_a, asks_b)
    assert np.array_equal(a.best_theta, b.best_theta) and a.best_score == b.best_score
    assert a.history == b.history
    first_other = ParticleSwarm(LOWER, UPPER, seed=8).ask()
    assert not all(np.array_equal(p, q) for p, q in zip(asks_a[0], first_other))


def test_bmarm_setting_is_90_evaluations():
    opt = ParticleSwarm(
        BMARM_LOWER, BMARM_UPPER, particles=6, iterations=15, inertia=0.73, phi_p=1.5, phi_g=1.5
    )
    asks = run(opt, lambda t: float(np.sum(t**2)))
    assert sum(len(c) for c in asks) == 90 and opt.iteration == 15
    assert all(len(c) == 6 for c in asks)
    assert [h["inertia"] for h in opt.history] == [0.73] * 14 + [None]


def test_global_best_improves_on_a_bowl():
    opt = ParticleSwarm(LOWER, UPPER, particles=8, iterations=25, seed=1)
    run(opt, bowl)
    bests = [h["best_score"] for h in opt.history]
    assert all(b1 <= b0 for b0, b1 in zip(bests, bests[1:]))
    assert bests[-1] < bests[0]
    assert bests[-1] < 1e-2
    assert opt.best_score == bowl(opt.best_theta) == bests[-1]


def test_resume_from_json_state_is_bit_identical():
    kwargs = dict(particles=5, iterations=12, seed=11, inertia_final=0.3, initial=[0.0, 0.0, 0.5])
    reference = ParticleSwarm(LOWER, UPPER, **kwargs)
    asks = run(reference, bowl)
    for k in (0, 1, 6, 11):
        opt = ParticleSwarm(LOWER, UPPER, **kwargs)
        for _ in range(k):
            candidates = opt.ask()
            opt.tell(candidates, [bowl(c) for c in candidates])
        state = opt.state_dict()
        assert state["kind"] == "particle_swarm"
        text = json.dumps(state)
        resumed = optimizer_from_state(json.loads(text))
        assert isinstance(resumed, ParticleSwarm) and resumed.iteration == k
        assert same_asks(run(resumed, bowl), asks[k:])
        assert np.array_equal(resumed.best_theta, reference.best_theta)
        assert resumed.best_score == reference.best_score
        assert json.dumps(resumed.state_dict()) == json.dumps(reference.state_dict())


def test_initial_places_particle_zero():
    start = np.array([0.25, -0.5, 1.0])
    seeded = ParticleSwarm(LOWER, UPPER, particles=4, initial=start).ask()
    plain = ParticleSwarm(LOWER, UPPER, particles=4).ask()
    np.testing.assert_array_equal(seeded[0], start)
    assert not np.array_equal(plain[0], start)
    for p, q in zip(seeded[1:], plain[1:]):  # the other particles are drawn exactly as without it
        np.testing.assert_array_equal(p, q)


def test_linear_inertia_decay_reaches_inertia_final_on_the_last_update():
    opt = ParticleSwarm(LOWER, UPPER, particles=3, iterations=6, inertia=0.9, inertia_final=0.3)
    assert [opt.inertia_at(k) for k in range(1, 6)] == pytest.approx([0.9, 0.75, 0.6, 0.45, 0.3])
    assert opt.inertia_at(1) == 0.9 and opt.inertia_at(5) == 0.3  # exactly
    with pytest.raises(ValueError, match="update"):
        opt.inertia_at(6)
    for _ in range(4):
        candidates = opt.ask()
        opt.tell(candidates, [bowl(c) for c in candidates])
    # replay the 5th (last) update by hand with w = inertia_final
    x, v, rng_state = opt.positions, opt.velocities, opt.state_dict()["rng"]
    candidates = opt.ask()
    opt.tell(candidates, [bowl(c) for c in candidates])
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = rng_state
    r_p, r_g = rng.random(x.shape), rng.random(x.shape)
    p_best, g_best = opt.personal_best, opt.best_theta
    expected_v = np.clip(0.3 * v + 1.5 * r_p * (p_best - x) + 1.5 * r_g * (g_best - x), -opt.v_max, opt.v_max)
    np.testing.assert_array_equal(opt.velocities, expected_v)
    np.testing.assert_array_equal(opt.positions, np.clip(x + expected_v, LOWER, UPPER))
    assert [h["inertia"] for h in opt.history] == [opt.inertia_at(k) for k in range(1, 6)]
    assert opt.history[-1]["inertia"] == 0.3
    opt.tell(opt.ask(), [0.0, 0.0, 0.0])
    assert opt.done and opt.history[-1]["inertia"] is None


def test_constant_inertia_and_single_update():
    opt = ParticleSwarm(LOWER, UPPER, iterations=2, inertia=0.5, inertia_final=0.1)
    assert opt.inertia_at(1) == 0.5
    run(opt, bowl)
    assert [h["inertia"] for h in opt.history] == [0.5, None]
    one = ParticleSwarm(LOWER, UPPER, iterations=1)
    assert len(run(one, bowl)) == 1 and one.history[0]["inertia"] is None


def test_personal_best_uses_less_or_equal_and_global_best_keeps_the_earliest_tie():
    opt = ParticleSwarm(LOWER, UPPER, particles=4, iterations=4)
    first = opt.ask()
    asks = run(opt, lambda t: 1.0)
    for got, want in zip(opt.personal_best, asks[-1]):  # equal scores move the personal best
        np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(opt.best_theta, first[0])  # the global best stays with the earliest
    assert opt.best_score == 1.0


def test_all_inf_scores_do_not_crash():
    opt = ParticleSwarm(LOWER, UPPER, particles=4, iterations=5)
    first = opt.ask()
    asks = run(opt, lambda t: math.inf)
    assert len(asks) == 5 and opt.best_score == math.inf
    np.testing.assert_array_equal(opt.best_theta, first[0])
    for got, want in zip(opt.personal_best, first):
        np.testing.assert_array_equal(got, want)
    assert np.all(opt.personal_best_scores == math.inf)
    for candidates in asks:
        assert all(np.all(np.isfinite(c)) and np.all(c >= LOWER) and np.all(c <= UPPER) for c in candidates)
    json.loads(json.dumps(opt.state_dict()))


def test_a_failing_particle_keeps_its_start_and_nan_is_inf():
    opt = ParticleSwarm(LOWER, UPPER, particles=3, iterations=4)
    first = opt.ask()
    while not opt.done:
        candidates = opt.ask()
        scores = [bowl(c) for c in candidates]
        scores[1] = math.inf
        scores[2] = math.nan if opt.iteration % 2 else math.inf
        opt.tell(candidates, scores)
    np.testing.assert_array_equal(opt.personal_best[1], first[1])
    np.testing.assert_array_equal(opt.personal_best[2], first[2])
    assert opt.personal_best_scores[1:].tolist() == [math.inf, math.inf]
    assert math.isfinite(opt.best_score) and opt.best_score == opt.personal_best_scores[0]


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(lower=None, upper=UPPER), "lower"),
        (dict(lower=LOWER, upper=None), "upper"),
        (dict(lower=[-1.0, -math.inf, 0.0], upper=UPPER), "lower"),
        (dict(lower=LOWER, upper=[1.0, 1.0, math.inf]), "upper"),
        (dict(lower=LOWER, upper=[1.0, 1.0]), "upper"),
        (dict(lower=LOWER, upper=[1.0, math.nan, 1.0]), "upper"),
        (dict(lower=[3.0, -1.0, 0.0], upper=UPPER), "lower"),
        (dict(lower=LOWER, upper=UPPER, particles=0), "particles"),
        (dict(lower=LOWER, upper=UPPER, particles=2.0), "particles"),
        (dict(lower=LOWER, upper=UPPER, iterations=0), "iterations"),
        (dict(lower=LOWER, upper=UPPER, inertia=-0.1), "inertia"),
        (dict(lower=LOWER, upper=UPPER, inertia=math.nan), "inertia"),
        (dict(lower=LOWER, upper=UPPER, inertia_final=-1.0), "inertia_final"),
        (dict(lower=LOWER, upper=UPPER, phi_p=-1.0), "phi_p"),
        (dict(lower=LOWER, upper=UPPER, phi_g=math.inf), "phi_g"),
        (dict(lower=LOWER, upper=UPPER, seed=-1), "seed"),
        (dict(lower=LOWER, upper=UPPER, seed=1.5), "seed"),
        (dict(lower=LOWER, upper=UPPER, initial=[0.0, 0.0, 2.0]), "initial"),
        (dict(lower=LOWER, upper=UPPER, initial=[0.0, 0.0]), "initial"),
        (dict(lower=LOWER, upper=UPPER, initial=[0.0, math.nan, 0.5]), "initial"),
    ],
)
def test_bad_arguments_raise(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ParticleSwarm(**kwargs)


def test_tell_must_get_the_last_ask_and_done_stops():
    opt = ParticleSwarm(LOWER, UPPER, particles=3, iterations=2)
    candidates = opt.ask()
    with pytest.raises(ValueError, match="candidates"):
        opt.tell(candidates[::-1], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="scores"):
        opt.tell(candidates, [1.0, 2.0])
    opt.tell(candidates, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="candidates"):
        opt.tell(candidates, [1.0, 2.0, 3.0])  # the swarm has moved
    opt.tell(opt.ask(), [1.0, 2.0, 3.0])
    assert opt.done
    with pytest.raises(RuntimeError):
        opt.ask()
    with pytest.raises(ValueError, match="candidates"):
        opt.tell(candidates, [1.0, 2.0, 3.0])
