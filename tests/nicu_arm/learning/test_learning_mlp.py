"""The MLP: gradients match finite differences, online BP learns, parameters round-trip."""

from __future__ import annotations

import numpy as np
import pytest

from nicu_arm.learning.mlp import MLP, Adam


@pytest.mark.parametrize(
    ("sizes", "hidden", "output"),
    [
        ((3, 4), "sigmoid", "sigmoid"),
        ((3, 5, 2), "sigmoid", "sigmoid"),
        ((3, 6, 5, 4), "tanh", "linear"),
        ((2, 3, 3), "tanh", "sigmoid"),
    ],
)
def test_gradients_match_finite_differences(sizes: tuple[int, ...], hidden: str, output: str):
    rng = np.random.default_rng(1)
    net = MLP(sizes, hidden, output, rng=rng)
    x = rng.normal(size=(7, sizes[0]))
    t = rng.uniform(size=(7, sizes[-1]))
    w = rng.uniform(0.1, 1.0, 7)
    _, d_w, d_b = net.gradients(x, t, w)
    eps = 1e-6
    for params, grads in ((net.weights, d_w), (net.biases, d_b)):
        for p, g in zip(params, grads, strict=True):
            for idx in np.ndindex(p.shape):
                old = p[idx]
                p[idx] = old + eps
                plus = net.gradients(x, t, w)[0]
                p[idx] = old - eps
                minus = net.gradients(x, t, w)[0]
                p[idx] = old
                assert (plus - minus) / (2 * eps) == pytest.approx(g[idx], abs=1e-8, rel=1e-5)


def test_online_backprop_fits_a_smooth_map():
    rng = np.random.default_rng(2)
    net = MLP((1, 10, 1), "sigmoid", "sigmoid", rng=rng)
    xs = rng.uniform(-1, 1, 2000)
    for x in np.tile(xs, 5):
        net.sgd_step(np.array([x]), np.array([0.5 + 0.4 * np.sin(2 * x)]), 0.7)
    grid = np.linspace(-1, 1, 50)[:, None]
    assert np.abs(net.forward(grid) - (0.5 + 0.4 * np.sin(2 * grid))).max() < 0.1


def test_adam_minibatches_reduce_loss():
    rng = np.random.default_rng(3)
    net = MLP((3, 32, 32, 4), "tanh", "linear", rng=rng)
    opt = Adam(net, 3e-3)
    x = rng.normal(size=(512, 3))
    t = np.tanh(x @ rng.normal(size=(3, 4)))
    first = net.gradients(x, t)[0]
    for _ in range(500):
        i = rng.integers(0, 512, 64)
        opt.step(x[i], t[i])
    assert net.gradients(x, t)[0] < 0.05 * first


def test_params_round_trip_and_single_row():
    net = MLP((3, 4, 2), rng=np.random.default_rng(4))
    other = MLP.from_config(net.config(), net.params())
    x = np.array([0.1, -0.2, 0.3])
    assert other.forward(x).shape == (2,)
    np.testing.assert_array_equal(other.forward(x), net.forward(x))
    with pytest.raises(ValueError):
        MLP((3, 5, 2)).set_params(net.params())


def test_input_gradient_matches_finite_differences():
    rng = np.random.default_rng(5)
    net = MLP((4, 6, 3), "tanh", "linear", rng=rng)
    x = rng.normal(size=(2, 4))
    d_out = rng.normal(size=(2, 3))
    _, _, d_x = net.backward(net.forward_all(x), d_out)
    eps = 1e-6
    for idx in np.ndindex(x.shape):
        step = np.zeros_like(x)
        step[idx] = eps
        numeric = np.sum(d_out * (net.forward(x + step) - net.forward(x - step))) / (2 * eps)
        assert numeric == pytest.approx(d_x[idx], rel=1e-5, abs=1e-8)


def test_input_gradient_alone_is_backwards_last_result():
    rng = np.random.default_rng(6)
    net = MLP((4, 8, 8, 3), "tanh", "linear", rng=rng)
    acts = net.forward_all(rng.normal(size=(5, 4)))
    d_out = rng.normal(size=(5, 3))
    np.testing.assert_array_equal(net.input_gradient(acts, d_out), net.backward(acts, d_out)[2])


def test_parameters_are_views_of_one_vector_and_adam_state_round_trips():
    rng = np.random.default_rng(7)
    net = MLP((3, 5, 2), "tanh", "linear", rng=rng)
    assert net.flat.size == 3 * 5 + 5 + 5 * 2 + 2
    net.flat[:] = np.arange(net.flat.size)
    assert net.weights[0][0, 1] == 1 and net.biases[0][0] == 15 and net.biases[1][1] == 31
    opt = Adam(net, 1e-2)
    x, t = rng.normal(size=(8, 3)), rng.normal(size=(8, 2))
    opt.step(x, t)
    state = opt.state()
    assert state["m/W0"].shape == (3, 5) and state["v/b1"].shape == (2,)
    twin = Adam(MLP.from_config(net.config(), net.params()), 1e-2)
    twin.load_state(state)
    opt.step(x, t)
    twin.step(x, t)
    np.testing.assert_array_equal(twin.net.flat, net.flat)
