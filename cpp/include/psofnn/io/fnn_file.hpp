#pragma once
//! The FuzzyNeuralNetwork map (a loop config's `controller.network`): inputs, rules, outputs, seed,
//! width_floor and the flat parameter lists centres, widths, weights.
#include <string>
#include <string_view>

#include "psofnn/io/yaml.hpp"
#include "psofnn/learning/fnn.hpp"

namespace psofnn::io {

//! Largest inputs / outputs count a network file may declare.
constexpr int kMaxFnnSide = 1000;
//! Largest rule count a network file may declare.
constexpr int kMaxFnnRules = 10000;
//! Largest parameter count (2 N M + M K) a network file may declare.
constexpr long long kMaxFnnParameters = 10'000'000;

//! A network from the map at `key`.
FuzzyNeuralNetwork read_fnn(const Key& key);
//! The map read_fnn reads back to the same network (exact numbers).
YAML::Node write_fnn(const FuzzyNeuralNetwork& network);

FuzzyNeuralNetwork parse_fnn(std::string_view text, std::string_view source = "network");
std::string fnn_to_yaml(const FuzzyNeuralNetwork& network);

}  // namespace psofnn::io
