"""FuzzyNeuralNetwork from Python: forward pass against the paper's equations, batches, gradients
against finite differences, training, far inputs, YAML round trip, copies and input validation."""
import copy

import numpy as np
import pytest

import psofnn as pf


def random_network(rng, n, m, k):
    net = pf.FuzzyNeuralNetwork(n, m, k)
    net.set_parameters(np.concatenate([rng.uniform(-1, 1, n * m), rng.uniform(0.4, 1.5, n * m),
                                       rng.uniform(-2, 2, m * k)]))
    return net


def literal_forward(p, n, m, k, x):
    """Eqs 11-14 written out with numpy, in the flat parameter layout."""
    centres = p[:n * m].reshape(m, n)  # rule-major
    widths = p[n * m:2 * n * m].reshape(m, n)
    weights = p[2 * n * m:].reshape(m, k)
    firing = np.exp(-((x - centres) / widths) ** 2).prod(axis=1)
    return (firing / firing.sum()) @ weights


def test_forward_matches_the_paper_equations_and_batches():
    rng = np.random.default_rng(1)
    for n, m, k in [(1, 1, 1), (2, 5, 1), (6, 15, 3), (3, 7, 2)]:
        net = random_network(rng, n, m, k)
        assert net.parameter_count == 2 * n * m + m * k
        xs = rng.uniform(-1.5, 1.5, (8, n))
        expected = np.array([literal_forward(net.parameters, n, m, k, x) for x in xs])
        np.testing.assert_allclose(net(xs[0]), expected[0], rtol=1e-12, atol=1e-14)
        batch = net(xs)
        assert batch.shape == (8, k)
        np.testing.assert_allclose(batch, expected, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(net.centres, net.parameters[:n * m].reshape(m, n).T)
        np.testing.assert_allclose(net.weights, net.parameters[2 * n * m:].reshape(m, k).T)


def test_gradient_matches_central_differences():
    rng = np.random.default_rng(2)
    net = random_network(rng, 3, 6, 2)
    x, target = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 2)
    analytic = net.gradient(x, target)
    p = net.parameters
    numeric = np.empty_like(p)
    for q in range(p.size):
        h = 1e-5 * max(1.0, abs(p[q]))
        values = []
        for sign in (1, -1):
            shifted = p.copy()
            shifted[q] += sign * h
            net.set_parameters(shifted)
            values.append(0.5 * np.sum((net(x) - target) ** 2))
        numeric[q] = (values[0] - values[1]) / (2 * h)
    net.set_parameters(p)
    assert np.linalg.norm(analytic - numeric) <= 1e-6 * np.linalg.norm(numeric)


def test_training_lowers_the_error_of_a_smooth_function():
    rng = np.random.default_rng(3)
    xs = rng.uniform(-2, 2, (300, 2))
    ys = (np.sin(xs[:, 0]) * np.cos(0.8 * xs[:, 1]))[:, None]
    net = pf.FuzzyNeuralNetwork(2, 25, 1, seed=4)
    net.initialize_from_ranges([-2, -2], [2, 2])
    before = np.sqrt(np.mean((net(xs) - ys) ** 2))
    for _ in range(200):
        for s in rng.permutation(len(xs)):
            net.train_step(xs[s], ys[s], 0.05)
    after = np.sqrt(np.mean((net(xs) - ys) ** 2))
    assert after < 0.05
    assert after < 0.1 * before


def test_train_step_returns_the_error_before_and_feedback_error_learning_agrees():
    rng = np.random.default_rng(5)
    net = random_network(rng, 2, 4, 2)
    twin = copy.deepcopy(net)
    x, target = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
    error = net(x) - target
    expected = net.parameters - 1e-3 * net.gradient(x, target)
    assert net.train_step(x, target, 1e-3) == pytest.approx(0.5 * np.sum(error ** 2), rel=1e-14)
    np.testing.assert_allclose(net.parameters, expected, rtol=1e-15, atol=1e-15)
    twin.train_with_output_error(x, error, 1e-3)
    np.testing.assert_allclose(twin.parameters, expected, rtol=1e-15, atol=1e-15)


def test_far_inputs_give_finite_outputs_and_gradients():
    rng = np.random.default_rng(6)
    net = random_network(rng, 4, 15, 3)
    for scale in (1e3, 1e8, 1e150, 1e300):
        x = scale * np.array([1.0, -0.5, 0.25, 1.0])
        assert np.all(np.isfinite(net(x)))
        assert np.all(np.isfinite(net.gradient(x, np.zeros(3))))
        net.train_step(x, np.zeros(3), 0.1)
        assert np.all(np.isfinite(net.parameters))


def test_yaml_round_trip_and_copies():
    rng = np.random.default_rng(7)
    net = random_network(rng, 3, 5, 2)
    net.width_floor = 1e-3
    back = pf.FuzzyNeuralNetwork.from_yaml(net.to_yaml())
    assert np.array_equal(back.parameters, net.parameters)
    assert back.width_floor == 1e-3
    assert (back.inputs, back.rules, back.outputs) == (3, 5, 2)
    clone = copy.copy(net)
    clone.train_step(np.zeros(3), np.ones(2), 0.5)
    assert np.array_equal(back.parameters, net.parameters)
    assert not np.array_equal(clone.parameters, net.parameters)
    assert repr(net) == "FuzzyNeuralNetwork(inputs=3, rules=5, outputs=2, parameters=40, width_floor=0.001)"


def test_bad_inputs_raise_value_errors():
    net = pf.FuzzyNeuralNetwork(2, 3, 1)
    with pytest.raises(ValueError, match="rules"):
        pf.FuzzyNeuralNetwork(2, 0, 1)
    with pytest.raises(ValueError, match="expected 2 values, got 3"):
        net(np.zeros(3))
    with pytest.raises(ValueError, match="columns"):
        net(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="dimensions"):
        net(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match=r"x\[1\]: must be finite"):
        net(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="target"):
        net.gradient(np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="learning_rate"):
        net.train_step(np.zeros(2), np.zeros(1), -0.1)
    p = net.parameters
    p[7] = -1.0
    with pytest.raises(ValueError, match=r"width of input 1, rule 0"):
        net.set_parameters(p)
    with pytest.raises(ValueError, match="expected 15 values"):
        net.set_parameters(np.ones(4))
    with pytest.raises(ValueError, match="must exceed lower"):
        net.initialize_from_ranges([0, 1], [1, 1])
    with pytest.raises(ValueError, match="width_floor"):
        net.width_floor = 0.0
    with pytest.raises(ValueError, match="network.weights: missing"):
        pf.FuzzyNeuralNetwork.from_yaml("inputs: 1\nrules: 1\noutputs: 1\ncentres: [0]\nwidths: [1]\n")


def test_network_size_has_a_limit_checked_before_allocating():
    # 2 * 50000 * 50000 overflows a 32-bit int; the check counts in 64 bits.
    with pytest.raises(ValueError, match=r"rules: 50000 inputs, 50000 rules and 3 outputs make 5000150000 "
                                         r"parameters, more than the limit 10000000"):
        pf.FuzzyNeuralNetwork(50000, 50000, 3)
    with pytest.raises(ValueError, match=r"inputs: must be in \[1, 1000\], got 65536"):
        pf.FuzzyNeuralNetwork.from_yaml("inputs: 65536\nrules: 65536\noutputs: 1\ncentres: []\nwidths: []\nweights: []\n")
    with pytest.raises(ValueError, match=r"rules: the network would have 20010000 parameters, more than the limit of 10000000"):
        pf.FuzzyNeuralNetwork.from_yaml("inputs: 1000\nrules: 10000\noutputs: 1\ncentres: []\nwidths: []\nweights: []\n")
    assert pf.FuzzyNeuralNetwork(6, 1000, 3).parameter_count == 15000
