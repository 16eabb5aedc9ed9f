#pragma once
//! The paper's adaptive-inertia particle swarm optimizer (section 4, eqs 27-29): OpenMP-parallel
//! evaluation, per-particle random streams, identical results for a seed whatever the thread count.
#include <Eigen/Core>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "psofnn/common.hpp"

namespace psofnn {

//! How the inertia weight w of eq 27 is chosen at iteration t of t_max.
enum class InertiaRule {
  //! Eq 29 as printed: fit <= fit_avg: (1 - t/t_max) w_max + (1 + t/t_max) w_min, else
  //! (1 - t/t_max) w_max + (t/t_max) w_min.
  Paper,
  //! Fitness-adaptive: particles better than the swarm average get less inertia,
  //! w_min + (w_max - w_min) (fit - fit_min) / (fit_avg - fit_min); the others w_max.
  Adaptive,
  //! w_max - (w_max - w_min) t / t_max for every particle.
  Linear,
};

//! What happens to a particle that leaves the box.
enum class BoundHandling {
  Clamp,    //!< put on the violated bound, that velocity component zeroed
  Reflect,  //!< mirrored back into the box, that velocity component reversed
  Periodic,  //!< re-enters through the opposite face, velocity kept (pyswarms' default)
};

std::string to_string(InertiaRule rule);
std::string to_string(BoundHandling handling);
//! "paper", "adaptive", "linear" / "clamp", "reflect", "periodic"; throw InvalidInputError otherwise.
InertiaRule inertia_rule_from_string(std::string_view name);
BoundHandling bound_handling_from_string(std::string_view name);

//! Most OpenMP threads a swarm may ask for (far beyond any machine's useful count).
constexpr int kMaxPsoThreads = 1024;

struct PsoOptions {
  int particles = 30;                         //!< swarm size (>= 2)
  int iterations = 1500;                      //!< swarm evaluations at most, the first included (>= 1)
  //! The defaults were chosen on a suite of 16 shifted, rotated problems (docs/decisions.md): w falling
  //! linearly 0.9 -> 0.4 (Shi & Eberhart 1998) with Clerc & Kennedy's c1 = c2 = 1.49618 and a
  //! clamp of half the range. The paper's settings: inertia = Paper, c1 = c2 = 2, clamp 0.2.
  InertiaRule inertia = InertiaRule::Linear;  //!< inertia weight rule
  double w_max = 0.9;                         //!< largest inertia weight [-]
  double w_min = 0.4;                         //!< smallest inertia weight [-], 0 <= w_min <= w_max
  double c1 = 1.49618;                        //!< cognitive acceleration factor [-], >= 0
  double c2 = 1.49618;                        //!< social acceleration factor [-], >= 0
  //! largest |v_d| as a fraction of upper_d - lower_d (> 0; inf: no clamp). Initial velocities are
  //! uniform within +-min(velocity_clamp, 1) (upper_d - lower_d).
  double velocity_clamp = 0.5;
  BoundHandling bounds = BoundHandling::Clamp;  //!< what a particle leaving the box does
  std::uint64_t seed = 0;                     //!< seed of every random stream
  //! OpenMP threads evaluating the swarm for C++ objectives, 0..kMaxPsoThreads (0 = OpenMP's
  //! default count). With more than one, every iteration runs on the team: that pays for objectives
  //! of about 10 us a call or more (the planner's take milliseconds); for cheaper ones the fork/join
  //! of each iteration costs more than it saves, far more on a loaded machine. No timing decides it,
  //! and no result depends on it.
  int threads = 1;
  std::optional<double> target;               //!< stop once the best cost <= target (finite)
  //! Stall termination: stop once the best cost improved by at most stall_tolerance |old best|
  //! over the last stall_iterations iterations (>= 0; 0: never).
  int stall_iterations = 0;
  double stall_tolerance = 0.0;  //!< relative improvement that counts as a stall [-], finite, >= 0

  //! Throws InvalidInputError naming the first invalid field.
  void validate() const;
  std::string describe() const;
};

//! The inertia weight the rule of `options` gives a particle of cost fit, at progress t/t_max, in a
//! swarm whose finite costs have mean fit_mean and minimum fit_min (+inf costs are worse than any).
double inertia_weight(const PsoOptions& options, double progress, double fit, double fit_mean, double fit_min);

//! Reported to the callback after every iteration.
struct PsoProgress {
  int iteration;    //!< iterations done, 1-based
  double best;      //!< best cost so far
  double mean;      //!< mean finite cost of this iteration (+inf when none was finite)
  int evaluations;  //!< objective calls so far
};

//! Why a run ended.
enum class PsoStop {
  Iterations,  //!< the iteration budget was used up
  Target,      //!< the best cost reached PsoOptions.target
  Stall,       //!< the stall criterion of PsoOptions.stall_iterations / stall_tolerance
  Callback,    //!< the callback returned false
};
//! "iterations", "target", "stall", "callback".
std::string to_string(PsoStop stop);

struct PsoResult {
  Eigen::VectorXd x;            //!< best position found
  double f;                     //!< its cost
  std::vector<double> history;  //!< best cost after each iteration (entry t-1 after iteration t)
  int evaluations;              //!< objective calls made
  int iterations;               //!< iterations done
  int nan_evaluations;          //!< calls that returned NaN or -inf (ranked as +inf, the worst)
  bool stopped_by_callback;     //!< the callback returned false
  PsoStop stop = PsoStop::Iterations;  //!< why the run ended (after `iterations` iterations)
  int parallel_iterations = 0;  //!< iterations whose evaluations ran on more than one thread
  int converged_iteration;      //!< first iteration (1-based) whose best is within 1 % of f
  std::string describe() const;
};

//! Cost of x, computed by worker `worker` in [0, max_workers()): each worker owns its workspace.
using PsoObjective = std::function<double(const Eigen::Ref<const Eigen::VectorXd>& x, int worker)>;
//! Fills costs (size particles) for the particles x dimension matrix of positions (one row per
//! particle), one call per iteration.
using PsoBatchObjective =
    std::function<void(const Eigen::Ref<const Eigen::MatrixXd>& positions, Eigen::Ref<Eigen::VectorXd> costs)>;
//! Called after each iteration; returning false stops the run, keeping the best so far.
using PsoCallback = std::function<bool(const PsoProgress&)>;

class AdaptivePso {
 public:
  //! Validates the box (same sizes, finite, lower < upper) and the options.
  AdaptivePso(Eigen::VectorXd lower, Eigen::VectorXd upper, PsoOptions options = {});

  int dimension() const { return static_cast<int>(lower_.size()); }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const PsoOptions& options() const { return options_; }
  //! Number of worker indices the objective may see.
  int max_workers() const { return workers_; }

  //! Evaluates the swarm in parallel. An exception thrown by f ends the run after the current
  //! iteration and is rethrown (the lowest particle's first).
  PsoResult minimize(const PsoObjective& f, const PsoCallback& callback = {});
  //! One call of f per iteration, on the calling thread.
  PsoResult minimize_batch(const PsoBatchObjective& f, const PsoCallback& callback = {});
  //! Places x (inside the box) as particle 0 of every later run.
  void set_initial_guess(const Eigen::Ref<const Eigen::VectorXd>& x);
  void clear_initial_guess() { initial_guess_.reset(); }

 private:
  template <class EvaluateSwarm>
  PsoResult run(EvaluateSwarm&& evaluate_swarm, const PsoCallback& callback);
  void initialize_swarm();
  std::uint64_t draw(int particle, int iteration, Eigen::Index d) const;
  void move_particle(int particle, int iteration);
  void confine(int particle, Eigen::Index d);
  // Stores cost as the particle's current cost (NaN and -inf become +inf) and updates its best.
  void record_cost(int particle, double cost);
  void update_inertia(int iteration);
  void elect_leader();  // replaces the leader only on a strictly lower best cost (ties keep it)
  double mean_finite_cost() const;
  bool stalled(const std::vector<double>& history) const;  // the stall criterion after the last entry

  Eigen::VectorXd lower_, upper_, max_speed_, initial_speed_;
  PsoOptions options_;
  int workers_;
  std::optional<Eigen::VectorXd> initial_guess_;
  std::vector<std::uint64_t> keys_;  // one random stream per particle: no shared RNG state
  Eigen::MatrixXd position_, velocity_, best_position_;  // dimension x particles
  Eigen::VectorXd cost_, best_cost_, inertia_;
  Eigen::VectorXi invalid_;  // 1 where the last cost was NaN or -inf
  int leader_ = 0;           // particle holding the swarm's best
  Eigen::VectorXd global_best_;  // its position, read by every particle while they move
  Eigen::MatrixXd batch_positions_;  // particles x dimension, for batch objectives
  Eigen::VectorXd batch_costs_;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace psofnn
