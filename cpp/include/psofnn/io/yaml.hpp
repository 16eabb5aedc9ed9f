#pragma once
//! What every psofnn file format shares: one file reader, one number reader, one number writer and
//! `Key`, a YAML node that knows its key path so every error can name it.
//!
//! Numbers are read by parse_number and written by format_number (psofnn/common.hpp).
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "psofnn/common.hpp"

namespace psofnn::io {

//! Largest file any reader accepts [bytes].
constexpr std::size_t kMaxFileBytes = std::size_t{64} << 20;

//! The whole content of a regular file. Throws InvalidInputError naming `what` and the path when the
//! path holds a NUL byte, does not name a regular file (directory, FIFO, device, ...), cannot be
//! read or is larger than kMaxFileBytes.
std::string read_file(const std::string& path, std::string_view what);
//! A regular file read in chunks, each passed to `chunk`, with read_file's checks but no size limit
//! (for readers that stream, and bound what they keep themselves).
void read_file_chunks(const std::string& path, std::string_view what,
                      const std::function<void(std::string_view)>& chunk);

//! Writes text to path; throws InvalidInputError naming `what` when it cannot.
void write_file(const std::string& path, std::string_view text, std::string_view what);

//! text safe to quote in a message: invalid UTF-8 and control bytes become \xNN, long text is cut.
std::string printable(std::string_view text);

//! Parses YAML text; throws InvalidInputError("<source>: invalid YAML: ...").
YAML::Node parse_yaml(std::string_view text, std::string_view source);

//! Emits a node in block style (flow style where a node asks for it); numbers keep their text.
std::string emit_yaml(const YAML::Node& node);

//! A scalar node holding format_number(value).
YAML::Node number_node(double value);
//! A flow-style list of format_number values.
YAML::Node list_node(const Eigen::Ref<const Eigen::VectorXd>& values);

//! A YAML node together with its key path ("controller.kp[2]"); every reader error names the path.
class Key {
 public:
  Key(YAML::Node node, std::string path) : node_(std::move(node)), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  //! Present and not null.
  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  bool is_map() const { return defined() && node_.IsMap(); }
  bool is_scalar() const { return defined() && node_.IsScalar(); }
  bool has(std::string_view key) const;
  //! The child `key` (undefined when absent or when this is not a map).
  Key operator[](std::string_view key) const;
  //! The i-th entry of a list.
  Key at(std::size_t i) const;
  std::size_t size() const { return node_.size(); }

  [[noreturn]] void fail(std::string_view what) const;
  //! The child `key`; fails with "missing required key" when it is absent.
  Key required(std::string_view key) const;
  //! Fails unless this is a map whose keys are all in `known`, each once.
  void map(const std::vector<std::string_view>& known) const;
  //! Fails unless this is a list.
  void sequence() const;

  std::string text() const;  //!< a scalar's text
  double number() const;
  long long integer() const;  //!< a whole number of magnitude <= 9e15
  int small_integer() const;  //!< a whole number that fits 32 bits
  bool boolean() const;
  std::uint64_t seed() const;  //!< a whole number >= 0
  //! One number per joint; a single number is used for every joint.
  VectorJ joints(int dof) const;
  //! A list of 1 to kMaxDof numbers.
  Eigen::VectorXd vector() const;
  //! A list of exactly `count` numbers.
  Eigen::VectorXd numbers(std::size_t count) const;
  //! A list of any length (at most max_size) of numbers.
  Eigen::VectorXd number_list(std::size_t max_size) const;

  //! The value of a name table entry; fails listing the names.
  template <typename T, std::size_t N>
  T choice(const Named<T> (&options)[N]) const {
    return value_of(options, printable(text()), location());
  }

  double number_or(std::string_view key, double fallback) const { return has(key) ? (*this)[key].number() : fallback; }
  VectorJ joints_or(std::string_view key, int dof, const VectorJ& fallback) const {
    return has(key) ? (*this)[key].joints(dof) : fallback;
  }

 private:
  std::string location() const;  // the path as error messages quote it

  YAML::Node node_;
  std::string path_;
};

//! Runs make(); an InvalidInputError it throws gets `path: ` in front.
template <typename F>
auto located(const std::string& path, F&& make) {
  try {
    return make();
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(path + ": " + e.what());
  }
}

}  // namespace psofnn::io
