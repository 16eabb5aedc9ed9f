#pragma once
//! A rest-to-rest move (start, goal, duration), the unit a plan is made for and a tuning family or a
//! held-out set varies (ScenarioPerturbation::move).
#include <random>
#include <string>

#include "psofnn/model/robot_model.hpp"

namespace psofnn {

//! A rest-to-rest joint move.
struct Move {
  VectorJ q_start;        //!< joint positions at the start [rad or m]
  VectorJ q_goal;         //!< joint positions at the goal [rad or m]
  double duration = 1.0;  //!< time from start to goal [s], finite and > 0

  //! Throws InvalidInputError naming `where`.<field> unless both ends hold dof finite values and the
  //! duration is finite and > 0.
  void validate(int dof, const std::string& where = "move") const;
  //! The same, and both ends within the model's joint limits.
  void validate(const RobotModel& model, const std::string& where = "move") const;
  //! One line, e.g. "0/0.3/-0.6 -> 1/0.9/-1.2 rad in 1.5 s".
  std::string describe() const;
};

//! The shortest duration [s] in which a quintic from q_start to q_goal keeps the model's speed,
//! acceleration and jerk limits (0 for a move that goes nowhere or a model without those limits).
double shortest_quintic_duration(const RobotModel& model, const VectorJ& q_start, const VectorJ& q_goal);

//! A move drawn around `nominal`: start and goal uniform per joint over the span of the nominal move
//! widened by `spread` on each side and kept `spread`/4 inside the position limits; the duration the
//! nominal's, or 1.25 x the shortest that keeps a quintic within the limits when that is longer.
Move draw_move(const RobotModel& model, const Move& nominal, double spread, std::mt19937_64& rng);

}  // namespace psofnn
