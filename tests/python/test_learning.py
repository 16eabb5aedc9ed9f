import numpy as np
import pytest
import yaml

import psofnn as pf


def test_learning_rule_keywords_validate_and_repr():
    rule = pf.LearningRule(leakage=0.01, normalized=True, dead_zone=0.02)
    assert "leakage=0.01" in repr(rule) and "normalized=True" in repr(rule)
    with pytest.raises(ValueError, match="dead_zone"):
        pf.LearningRule(dead_zone=-1.0)


def test_network_projection_bounds_a_huge_rate():
    net = pf.FuzzyNeuralNetwork(2, 4, 1, seed=1)
    p0 = np.array(net.parameters)
    net.set_learning_bounds(p0 - 0.5, p0 + 0.5)
    net.learning_rule = pf.LearningRule(normalized=True)
    for k in range(500):
        net.train_with_output_error(np.array([np.sin(k), np.cos(k)]), np.array([-3.0]), 50.0)
    assert np.all(np.abs(np.array(net.parameters) - p0) <= 0.5 + 1e-12)
    with pytest.raises(ValueError, match="upper"):
        net.set_learning_bounds(p0, p0 - 1.0)


def test_controller_learning_rule_round_trips_through_the_loop_config(tmp_path):
    robot = pf.robots.paper3()
    rule = pf.LearningRule(leakage=0.05, normalized=False, dead_zone=0.01)
    c = pf.FnnController(robot, kp=40.0, kd=1.0, learning_rate=0.01, learning=rule, projection=False)
    learning = yaml.safe_load(c.to_yaml())["learning"]
    assert learning == {"leakage": pytest.approx(0.05), "normalized": False, "dead_zone": pytest.approx(0.01),
                        "memberships": True, "projection": False, "weight_range": pytest.approx(0.2)}
    default = yaml.safe_load(pf.FnnController(robot, kp=40.0, kd=1.0, learning_rate=0.01).to_yaml())["learning"]
    assert default == {"leakage": pytest.approx(0.01), "normalized": True, "dead_zone": 0, "memberships": False,
                       "projection": True, "weight_range": pytest.approx(0.2)}
    config = ("robot: paper3\nreference: {type: quintic, q0: [0, 0.3, -0.6], qf: [1, 0.9, -1.2], duration: 1}\n"
              "steps: 10\ncontroller:\n  type: fnn\n  kp: 40\n  kd: 1\n  learning: {leakage: -1}\n")
    with pytest.raises(ValueError, match="controller.learning.leakage"):
        pf.ControlLoop.from_yaml(config)
    with pytest.raises(ValueError, match="controller.learning.rate: unknown key"):
        pf.ControlLoop.from_yaml(config.replace("leakage: -1", "rate: 1"))
