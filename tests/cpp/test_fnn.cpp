#include "psofnn/io/fnn_file.hpp"
#include "psofnn/learning/fnn.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/trajectory/reference_spec.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace {

using psofnn::FuzzyNeuralNetwork;
using psofnn::InvalidInputError;
using psofnn::testing::uniform_vector;

// A network with random centres in [-1, 1], widths in [0.4, 1.5] and weights in [-2, 2].
FuzzyNeuralNetwork random_network(std::mt19937_64& rng, int n, int m, int k) {
  FuzzyNeuralNetwork net(n, m, k);
  Eigen::VectorXd p(net.parameter_count());
  p << uniform_vector(rng, n * m, -1.0, 1.0), uniform_vector(rng, n * m, 0.4, 1.5), uniform_vector(rng, m * k, -2.0, 2.0);
  net.set_parameters(p);
  return net;
}

// Eqs 11-14 evaluated literally, in the flat parameter layout, for cross-checking.
Eigen::VectorXd literal_forward(const Eigen::VectorXd& p, int n, int m, int k, const Eigen::VectorXd& x) {
  std::vector<double> firing(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j) {
    double product = 1.0;
    for (int i = 0; i < n; ++i) {
      const double a = p[j * n + i], sigma = p[n * m + j * n + i];
      product *= std::exp(-(x[i] - a) * (x[i] - a) / (sigma * sigma));
    }
    firing[static_cast<std::size_t>(j)] = product;
  }
  const double total = std::accumulate(firing.begin(), firing.end(), 0.0);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(k);
  for (int j = 0; j < m; ++j) {
    for (int o = 0; o < k; ++o) y[o] += p[2 * n * m + j * k + o] * firing[static_cast<std::size_t>(j)] / total;
  }
  return y;
}

double loss(FuzzyNeuralNetwork& net, const Eigen::VectorXd& x, const Eigen::VectorXd& target) {
  return 0.5 * (net.forward(x) - target).squaredNorm();
}

TEST(FuzzyNeuralNetwork, RejectsSizesBelowOne) {
  EXPECT_THROW(FuzzyNeuralNetwork(0, 3, 1), InvalidInputError);
  EXPECT_THROW(FuzzyNeuralNetwork(2, 0, 1), InvalidInputError);
  EXPECT_THROW(FuzzyNeuralNetwork(2, 3, -1), InvalidInputError);
  try {
    FuzzyNeuralNetwork(2, 0, 1);
    FAIL() << "no exception";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("rules"), std::string::npos) << e.what();
  }
}

TEST(FuzzyNeuralNetwork, ForwardMatchesTheLiteralEquations) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 6, m = 1 + (trial * 7) % 15, k = 1 + trial % 3;
    FuzzyNeuralNetwork net = random_network(rng, n, m, k);
    EXPECT_EQ(net.parameter_count(), 2 * n * m + m * k);
    const Eigen::VectorXd x = uniform_vector(rng, n, -1.5, 1.5);
    const Eigen::VectorXd expected = literal_forward(net.parameters(), n, m, k, x);
    const Eigen::VectorXd y = net.forward(x);
    ASSERT_EQ(y.size(), k);
    EXPECT_LE((y - expected).norm(), 1e-12 * (1.0 + expected.norm())) << "trial " << trial;
    EXPECT_NEAR(net.normalized_firing().sum(), 1.0, 1e-14);
  }
}

TEST(FuzzyNeuralNetwork, GradientMatchesCentralDifferences) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 25; ++trial) {
    const int n = 1 + trial % 5, m = 2 + (trial * 3) % 14, k = 1 + trial % 3;
    FuzzyNeuralNetwork net = random_network(rng, n, m, k);
    const Eigen::VectorXd x = uniform_vector(rng, n, -1.5, 1.5);
    const Eigen::VectorXd target = uniform_vector(rng, k, -1.0, 1.0);
    const Eigen::VectorXd analytic = net.gradient(x, target);
    const Eigen::VectorXd p = net.parameters();
    Eigen::VectorXd numeric(p.size());
    for (Eigen::Index q = 0; q < p.size(); ++q) {
      const double h = 1e-5 * std::max(1.0, std::abs(p[q]));
      Eigen::VectorXd shifted = p;
      shifted[q] = p[q] + h;
      net.set_parameters(shifted);
      const double up = loss(net, x, target);
      shifted[q] = p[q] - h;
      net.set_parameters(shifted);
      numeric[q] = (up - loss(net, x, target)) / (2.0 * h);
    }
    net.set_parameters(p);
    EXPECT_LE((analytic - numeric).norm(), 1e-6 * numeric.norm()) << "trial " << trial;
    for (Eigen::Index q = 0; q < p.size(); ++q) {
      EXPECT_NEAR(analytic[q], numeric[q], 1e-6 * std::max(1e-3, std::abs(numeric[q])))
          << "trial " << trial << " parameter " << q;
    }
  }
}

TEST(FuzzyNeuralNetwork, TrainingStepsFollowTheGradient) {
  std::mt19937_64 rng(5);
  FuzzyNeuralNetwork net = random_network(rng, 3, 6, 2);
  const Eigen::VectorXd x = uniform_vector(rng, 3, -1.0, 1.0), target = uniform_vector(rng, 2, -1.0, 1.0);
  const double lr = 1e-3;
  FuzzyNeuralNetwork by_error = net;
  const double before = loss(net, x, target);
  const Eigen::VectorXd expected = net.parameters() - lr * net.gradient(x, target);
  EXPECT_DOUBLE_EQ(net.train_step(x, target, lr), before);
  EXPECT_LE((net.parameters() - expected).norm(), 1e-15 * expected.norm());
  EXPECT_LT(loss(net, x, target), before);
  // Feedback-error learning with dE/dy = y - target is the same step.
  const Eigen::VectorXd error = by_error.forward(x) - target;
  by_error.train_with_output_error(x, error, lr);
  EXPECT_LE((by_error.parameters() - expected).norm(), 1e-15 * expected.norm());
}

TEST(FuzzyNeuralNetwork, TrainingKeepsWidthsAboveTheFloor) {
  std::mt19937_64 rng(9);
  FuzzyNeuralNetwork net = random_network(rng, 2, 5, 1);
  net.set_width_floor(0.05);
  const int nm = 2 * 5;
  for (int step = 0; step < 50; ++step) {
    net.train_step(uniform_vector(rng, 2, -1.0, 1.0), uniform_vector(rng, 1, -30.0, 30.0), 5.0);
  }
  EXPECT_GE(net.parameters().segment(nm, nm).minCoeff(), 0.05);
  EXPECT_TRUE(net.parameters().allFinite());
  EXPECT_THROW(net.set_width_floor(0.0), InvalidInputError);
  EXPECT_THROW(net.set_width_floor(std::nan("")), InvalidInputError);
}

TEST(FuzzyNeuralNetwork, InputsFarFromEveryCentreStayFinite) {
  std::mt19937_64 rng(3);
  FuzzyNeuralNetwork net = random_network(rng, 4, 15, 3);
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(3, 0.5);
  for (double scale : {30.0, 1e3, 1e8, 1e150, 1e300, -1.7e308}) {
    const Eigen::VectorXd x = scale * (Eigen::VectorXd(4) << 1.0, -0.5, 0.25, 1.0).finished();
    const Eigen::VectorXd y = net.forward(x);
    EXPECT_TRUE(y.allFinite()) << scale;
    EXPECT_NEAR(net.normalized_firing().sum(), 1.0, 1e-14) << scale;
    // So far away, the output is the nearest rule's weights (the softmax saturates).
    if (std::abs(scale) >= 1e8) {
      Eigen::Index nearest = 0;
      (net.centres().colwise() - x).cwiseQuotient(net.widths()).colwise().squaredNorm().minCoeff(&nearest);
      if (std::abs(scale) < 1e150) EXPECT_LE((y - net.weights().col(nearest)).norm(), 1e-12) << scale;
    }
    EXPECT_TRUE(net.gradient(x, target).allFinite()) << scale;
    FuzzyNeuralNetwork copy = net;
    copy.train_step(x, target, 0.1);
    EXPECT_TRUE(copy.parameters().allFinite()) << scale;
  }
}

TEST(FuzzyNeuralNetwork, SaturatedInputPicksTheNearestRule) {
  FuzzyNeuralNetwork net(1, 3, 1);
  Eigen::VectorXd p(9);
  p << -1e299, 0.0, 1e299, 1.0, 1.0, 1.0, 10.0, 20.0, 30.0;
  net.set_parameters(p);
  // ((x - a) / sigma)^2 overflows for every rule: the rules are told apart in log space.
  EXPECT_EQ(net.forward(Eigen::VectorXd::Constant(1, 1e300))[0], 30.0);
  EXPECT_EQ(net.forward(Eigen::VectorXd::Constant(1, -1e300))[0], 10.0);
}

TEST(FuzzyNeuralNetwork, HotCallsDoNotAllocate) {
  std::mt19937_64 rng(1);
  FuzzyNeuralNetwork net = random_network(rng, 6, 15, 3);
  const Eigen::VectorXd x = uniform_vector(rng, 6, -1.0, 1.0), target = uniform_vector(rng, 3, -1.0, 1.0);
  const Eigen::VectorXd far = Eigen::VectorXd::Constant(6, 1e300);
  const psofnn::VectorJ bounded = x;  // inline storage binds to the Ref without a copy too
  psofnn::testing::AllocationCounter counter;
  double sum = 0.0;
  for (int step = 0; step < 100; ++step) {
    sum += net.forward(x)[0] + net.forward(far)[0] + net.forward(bounded)[0];
    sum += net.gradient(x, target)[0];
    sum += net.train_step(x, target, 1e-3);
    net.train_with_output_error(x, target, 1e-3);
    net.set_parameters(net.parameters());
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(FuzzyNeuralNetwork, CopiesAreIndependent) {
  std::mt19937_64 rng(2);
  FuzzyNeuralNetwork net = random_network(rng, 2, 4, 2);
  const Eigen::VectorXd before = net.parameters();
  FuzzyNeuralNetwork copy = net;
  const Eigen::VectorXd x = uniform_vector(rng, 2, -1.0, 1.0), target = uniform_vector(rng, 2, -1.0, 1.0);
  const Eigen::VectorXd y = net.forward(x);
  for (int step = 0; step < 10; ++step) copy.train_step(x, target, 0.1);
  EXPECT_EQ(net.parameters(), before);
  EXPECT_NE(copy.parameters(), before);
  EXPECT_EQ(net.forward(x), y);
}

TEST(FuzzyNeuralNetwork, BadInputsAreRejected) {
  FuzzyNeuralNetwork net(2, 3, 1);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(2), t = Eigen::VectorXd::Zero(1);
  EXPECT_THROW(net.forward(Eigen::VectorXd::Zero(3)), InvalidInputError);
  EXPECT_THROW(net.forward((Eigen::VectorXd(2) << 0.0, std::nan("")).finished()), InvalidInputError);
  EXPECT_THROW(net.forward(Eigen::VectorXd::Constant(2, INFINITY)), InvalidInputError);
  EXPECT_THROW(net.gradient(x, Eigen::VectorXd::Zero(2)), InvalidInputError);
  EXPECT_THROW(net.gradient(x, Eigen::VectorXd::Constant(1, NAN)), InvalidInputError);
  EXPECT_THROW(net.train_step(x, t, 0.0), InvalidInputError);
  EXPECT_THROW(net.train_step(x, t, -1.0), InvalidInputError);
  EXPECT_THROW(net.train_step(x, t, NAN), InvalidInputError);
  EXPECT_THROW(net.train_with_output_error(x, Eigen::VectorXd::Zero(2), 0.1), InvalidInputError);
  EXPECT_THROW(net.train_with_output_error(x, Eigen::VectorXd::Constant(1, NAN), 0.1), InvalidInputError);
  Eigen::VectorXd p = net.parameters();
  EXPECT_THROW(net.set_parameters(p.head(5)), InvalidInputError);
  p[1] = NAN;
  EXPECT_THROW(net.set_parameters(p), InvalidInputError);
  p = net.parameters();
  p[6 + 3] = 0.0;  // the width of input 1, rule 1
  try {
    net.set_parameters(p);
    FAIL() << "no exception";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("input 1, rule 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(net.parameters()[9], FuzzyNeuralNetwork(2, 3, 1).parameters()[9]);  // unchanged
  EXPECT_THROW(net.initialize_from_ranges(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)), InvalidInputError);
  EXPECT_THROW(net.initialize_from_ranges(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1)), InvalidInputError);
  EXPECT_THROW(net.initialize_from_ranges(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, INFINITY)),
               InvalidInputError);
}

TEST(FuzzyNeuralNetwork, InitializationFillsTheBoxBySeed) {
  const Eigen::VectorXd lower = (Eigen::VectorXd(3) << -2.0, 0.0, 10.0).finished();
  const Eigen::VectorXd upper = (Eigen::VectorXd(3) << 2.0, 0.5, 40.0).finished();
  const int m = 8;
  FuzzyNeuralNetwork net(3, m, 2, 42), twin(3, m, 2, 42), other(3, m, 2, 43);
  for (FuzzyNeuralNetwork* n : {&net, &twin, &other}) n->initialize_from_ranges(lower, upper);
  EXPECT_EQ(net.parameters(), twin.parameters());
  EXPECT_NE(net.parameters(), other.parameters());
  for (int i = 0; i < 3; ++i) {
    // Latin hypercube: exactly one centre in each of the m strata of every input.
    std::vector<int> strata;
    for (int j = 0; j < m; ++j) {
      const double c = net.centres()(i, j);
      ASSERT_GE(c, lower[i]);
      ASSERT_LE(c, upper[i]);
      strata.push_back(static_cast<int>((c - lower[i]) / (upper[i] - lower[i]) * m));
    }
    std::sort(strata.begin(), strata.end());
    for (int j = 0; j < m; ++j) EXPECT_EQ(strata[j], j);
    EXPECT_NEAR(net.widths().row(i).minCoeff(), (upper[i] - lower[i]) / std::cbrt(m), 1e-12);
    EXPECT_NEAR(net.widths().row(i).maxCoeff(), (upper[i] - lower[i]) / std::cbrt(m), 1e-12);
  }
  EXPECT_EQ(net.weights().norm(), 0.0);
  EXPECT_EQ(net.forward(lower).norm(), 0.0);
}

TEST(FuzzyNeuralNetwork, YamlRoundTripsBitForBit) {
  std::mt19937_64 rng(4);
  FuzzyNeuralNetwork net = random_network(rng, 3, 5, 2);
  net.set_width_floor(1e-4 / 3.0);
  const FuzzyNeuralNetwork back = psofnn::io::parse_fnn(psofnn::io::fnn_to_yaml(net));
  EXPECT_EQ(back.inputs(), 3);
  EXPECT_EQ(back.rules(), 5);
  EXPECT_EQ(back.outputs(), 2);
  EXPECT_EQ(back.width_floor(), net.width_floor());
  EXPECT_EQ(back.parameters(), net.parameters());
  EXPECT_EQ(psofnn::io::fnn_to_yaml(back), psofnn::io::fnn_to_yaml(net));
}

TEST(FuzzyNeuralNetwork, YamlErrorsNameTheKey) {
  const auto message = [](const std::string& text) {
    try {
      psofnn::io::parse_fnn(text);
    } catch (const InvalidInputError& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const std::string sizes = "inputs: 1\nrules: 1\noutputs: 1\n";
  EXPECT_EQ(message(sizes + "centres: [0]\nwidths: [1]\nweights: [2]\n"), "no exception");
  EXPECT_NE(message("inputs: 2\nrules: 2\n").find("network.outputs: missing required key"), std::string::npos);
  EXPECT_NE(message("[1, 2]").find("mapping"), std::string::npos);
  EXPECT_NE(message("inputs: [").find("YAML"), std::string::npos);
  EXPECT_NE(message("inputs: two\nrules: 2\noutputs: 1").find("network.inputs: must be a number"), std::string::npos);
  EXPECT_NE(message(sizes + "centres: [0]\nwidths: [1]\n").find("network.weights: missing"), std::string::npos);
  EXPECT_NE(message(sizes + "centres: [0]\nwidths: [1]\nweights: [2, 3]\n").find("network.weights: must be a list of 1 numbers"), std::string::npos);
  EXPECT_NE(message(sizes + "centres: [0]\nwidths: [-1]\nweights: [2]\n").find("must be > 0"), std::string::npos);
  EXPECT_NE(message(sizes + "width_floor: 0\ncentres: [0]\nwidths: [1]\nweights: [2]\n").find("width_floor"),
            std::string::npos);
}

// Online training: shuffled epochs of train_step over the samples.
double train(FuzzyNeuralNetwork& net, const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& ys,
             int epochs, double lr, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> order(xs.size());
  std::iota(order.begin(), order.end(), 0);
  double total = 0.0;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    total = 0.0;
    for (std::size_t s : order) total += net.train_step(xs[s], ys[s], lr);
  }
  return total;
}

double rms_error(FuzzyNeuralNetwork& net, const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& ys) {
  double sum = 0.0;
  for (std::size_t s = 0; s < xs.size(); ++s) sum += (net.forward(xs[s]) - ys[s]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(xs.size() * static_cast<std::size_t>(ys[0].size())));
}

double rms(const std::vector<Eigen::VectorXd>& ys) {
  double sum = 0.0;
  for (const auto& y : ys) sum += y.squaredNorm();
  return std::sqrt(sum / static_cast<double>(ys.size() * static_cast<std::size_t>(ys[0].size())));
}

TEST(FuzzyNeuralNetworkLearning, FitsASmooth2DFunction) {
  std::mt19937_64 rng(2024);
  const auto f = [](const Eigen::VectorXd& x) {
    return Eigen::VectorXd::Constant(1, std::sin(x[0]) * std::cos(0.8 * x[1]));
  };
  std::vector<Eigen::VectorXd> train_x, train_y, test_x, test_y;
  for (int s = 0; s < 400; ++s) {
    train_x.push_back(uniform_vector(rng, 2, -2.0, 2.0));
    train_y.push_back(f(train_x.back()));
  }
  for (int s = 0; s < 200; ++s) {
    test_x.push_back(uniform_vector(rng, 2, -2.0, 2.0));
    test_y.push_back(f(test_x.back()));
  }
  FuzzyNeuralNetwork net(2, 25, 1, 1);
  net.initialize_from_ranges(Eigen::VectorXd::Constant(2, -2.0), Eigen::VectorXd::Constant(2, 2.0));
  const double initial = rms_error(net, test_x, test_y);
  train(net, train_x, train_y, 300, 0.05, 3);
  const double trained = rms_error(net, test_x, test_y);
  std::printf("2-D fit: test RMS error %.4g -> %.4g (signal RMS %.4g)\n", initial, trained, rms(test_y));
  EXPECT_LT(trained, 0.03);
  EXPECT_LT(trained, 0.1 * initial);
}

TEST(FuzzyNeuralNetworkLearning, LearnsPaper3InverseDynamicsAlongTheMove) {
  psofnn::Dynamics dynamics(psofnn::testing::paper3());
  const Eigen::Vector3d q0(0.0, 0.3, -0.6), qf(1.0, 0.9, -1.2);
  const psofnn::QuinticTrajectory move(q0, qf, 1.5);
  psofnn::TrajectorySample sample;
  std::vector<Eigen::VectorXd> train_x, train_y, test_x, test_y;
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(9, INFINITY), upper = -lower;
  for (int step = 0; step <= 300; ++step) {
    move.sample(0.005 * step, sample);
    Eigen::VectorXd x(9);
    x << sample.q, sample.qd, sample.qdd;
    const Eigen::VectorXd tau = dynamics.inverse_dynamics(sample.q, sample.qd, sample.qdd);
    lower = lower.cwiseMin(x);
    upper = upper.cwiseMax(x);
    (step % 2 == 0 ? train_x : test_x).push_back(x);
    (step % 2 == 0 ? train_y : test_y).push_back(tau);
  }
  FuzzyNeuralNetwork net(9, 15, 3, 5);
  net.initialize_from_ranges(lower, upper);
  const double initial = rms_error(net, test_x, test_y);
  train(net, train_x, train_y, 400, 0.05, 8);
  const double trained = rms_error(net, test_x, test_y);
  std::printf("paper3 inverse dynamics: test RMS error %.4g -> %.4g N m (torque RMS %.4g N m)\n", initial, trained,
              rms(test_y));
  EXPECT_LT(trained, 0.01 * rms(test_y));
}

}  // namespace
