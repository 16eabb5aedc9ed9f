#pragma once
//! The paper's five-layer fuzzy neural network (section 3): Gaussian fuzzification, product
//! inference, normalization and a weighted-sum output, with exact gradients and online learning.
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "psofnn/common.hpp"

namespace psofnn {

//! What keeps online learning bounded, from adaptive control (docs/tutorial.md, "The stable learning rule").
//! With every field at its default a step is the plain gradient step of eqs 24-26.
struct LearningRule {
  //! sigma-modification: each step also moves p by -min(1, rate leakage) (p - p_set), p_set the
  //! parameters last given to set_parameters() [-].
  double leakage = 0.0;
  //! Normalized rate: the gradient step is rate / (1 + ||g||^2) g, so its length stays below rate / 2
  //! however large the error.
  bool normalized = false;
  //! Dead zone of feedback-error learning: no step while every |output_error| <= dead_zone
  //! (output units), so sensor noise at rest does not integrate into the parameters.
  double dead_zone = 0.0;
  //! Whether steps also move the centres and widths; false: only the rule weights learn, so the
  //! network stays linear in what it learns (the memberships keep their set values, and their
  //! derivatives are not computed).
  bool memberships = true;

  //! Throws InvalidInputError naming where.<field>.
  void validate(const std::string& where) const;
};

//! y_k(x) = sum_j w_jk O_j(x), O_j = softmax_j(s_j), s_j = -sum_i ((x_i - a_ij) / sigma_ij)^2.
//!
//! The firing strengths exp(s_j) of eq 12 are normalized in log space (eq 13 as a softmax), so
//! the output stays finite for any finite input, however far it lies from every centre.
//! Every buffer is allocated by the constructor: forward, gradient and the training steps
//! never touch the heap. Copies are independent networks (one per worker thread).
//! Largest network (2 N M + M K parameters, 8 bytes each, about 0.8 GB over its buffers).
constexpr long long kMaxFnnParameters = 10'000'000;

class FuzzyNeuralNetwork {
 public:
  //! inputs N, rules M, outputs K (each >= 1, at most kMaxFnnParameters). Parameters start as
  //! initialize_from_ranges(-1, +1) with this seed.
  FuzzyNeuralNetwork(int inputs, int rules, int outputs, std::uint64_t seed = 0);

  int inputs() const { return inputs_; }
  int rules() const { return rules_; }
  int outputs() const { return outputs_; }
  //! 2 N M + M K.
  int parameter_count() const { return static_cast<int>(parameters_.size()); }
  std::uint64_t seed() const { return seed_; }

  //! y(x), size outputs(). Throws InvalidInputError for a wrong size or a non-finite entry. The same
  //! input with unchanged parameters returns the stored pass (a control cycle's forward, then update).
  const Eigen::VectorXd& forward(const Eigen::Ref<const Eigen::VectorXd>& x);
  //! dE/dp of E = 1/2 ||y(x) - target||^2 in the layout of parameters(); also refreshes forward().
  const Eigen::VectorXd& gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& target);
  //! One gradient-descent step p -= learning_rate dE/dp (eqs 24-26) under learning_rule(), then the
  //! projection onto learning_bounds() and widths >= width_floor(). Returns E before the step.
  double train_step(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& target,
                    double learning_rate);
  //! Feedback-error learning: p -= learning_rate (dy/dp)^T output_error, i.e. a step with dE/dy
  //! given directly (size outputs()), under learning_rule() (dead zone included), then the
  //! projection and the width floor.
  void train_with_output_error(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& output_error, double learning_rate);

  //! Flat parameters: centres a_ij (N x M, rule-major: all inputs of rule 0, then rule 1, ...),
  //! widths sigma_ij (same layout), weights w_jk (M x K, rule-major).
  const Eigen::VectorXd& parameters() const { return parameters_; }
  //! Validates the size, finiteness and widths > 0, then copies; allocation-free.
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p);
  //! Centres by Latin-hypercube sampling of the box (seeded by seed()), every width the spacing
  //! (upper_i - lower_i) / M^(1/N) of a grid of M points filling the box, weights zero.
  void initialize_from_ranges(const Eigen::Ref<const Eigen::VectorXd>& lower,
                              const Eigen::Ref<const Eigen::VectorXd>& upper);

  //! Leakage, normalization and dead zone of every training step (default: none).
  const LearningRule& learning_rule() const { return rule_; }
  //! Validates and takes the rule; allocation-free.
  void set_learning_rule(const LearningRule& rule);
  //! Box every training step projects the parameters onto (default: unbounded).
  const Eigen::VectorXd& learning_lower() const { return lower_; }
  const Eigen::VectorXd& learning_upper() const { return upper_; }
  //! Validates (sizes, lower <= upper, no NaN) and takes the box; allocation-free.
  void set_learning_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower, const Eigen::Ref<const Eigen::VectorXd>& upper);

  //! Smallest width a training step leaves (input units); default 1e-6.
  double width_floor() const { return width_floor_; }
  //! Throws InvalidInputError unless floor is finite and > 0. Takes effect at the next step.
  void set_width_floor(double floor);


  //! Centres as an N x M matrix (column j = rule j).
  Eigen::Map<const Eigen::MatrixXd> centres() const;
  //! Widths as an N x M matrix.
  Eigen::Map<const Eigen::MatrixXd> widths() const;
  //! Weights as a K x M matrix (column j = rule j).
  Eigen::Map<const Eigen::MatrixXd> weights() const;
  //! Normalized firing strengths O_j of the last forward pass (eq 13), size M.
  const Eigen::VectorXd& normalized_firing() const { return firing_; }

 private:
  Eigen::Map<Eigen::MatrixXd> mutable_block(Eigen::Index offset, Eigen::Index rows);
  void log_firing(const Eigen::Ref<const Eigen::VectorXd>& x);
  void normalize_far_input(const Eigen::Ref<const Eigen::VectorXd>& x);
  // Fills gradient_ for dE/dy = dy, after forward(); the centres' and widths' part only when
  // memberships is set (the rest of gradient_ is then left as it was).
  void backpropagate(const Eigen::Ref<const Eigen::VectorXd>& dy, bool memberships);
  void descend(double learning_rate);

  int inputs_, rules_, outputs_;
  std::uint64_t seed_;
  double width_floor_ = 1e-6;
  LearningRule rule_;
  bool saturated_ = false;  // the last forward pass took the far-input path
  bool cached_ = false;     // the buffers hold the pass for last_input_ and the current parameters
  Eigen::VectorXd parameters_;
  Eigen::VectorXd anchor_;        // parameters last set: the leakage's target
  Eigen::VectorXd lower_, upper_; // projection box of the training steps
  Eigen::VectorXd gradient_;
  Eigen::MatrixXd scaled_;  // (x_i - a_ij) / sigma_ij, N x M
  Eigen::VectorXd replicated_;  // a per-input or per-rule value laid out like scaled_, N M
  Eigen::VectorXd log_firing_;  // s_j, M
  Eigen::VectorXd firing_;      // O_j, M
  Eigen::VectorXd rule_error_;  // dE/dO_j, then dE/ds_j, M
  Eigen::VectorXd output_;      // y, K
  Eigen::VectorXd last_input_;  // x of the stored pass, N
  Eigen::VectorXd output_error_;  // y - target, K
};

}  // namespace psofnn
