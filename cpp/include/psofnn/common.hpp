#pragma once
//! Shared types, bounded storage and the error hierarchy of psofnn.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace psofnn {

//! Largest chain the allocation-free workspaces support.
constexpr int kMaxDof = 12;

//! Joint-space vector with inline storage: resizing up to kMaxDof never touches the heap.
using VectorJ = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
//! Joint-space matrix with inline storage.
using MatrixJ = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
//! One flag per joint, inline storage.
using JointFlags = Eigen::Array<bool, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
//! One counter per joint, inline storage.
using JointCounts = Eigen::Array<int, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
//! Geometric Jacobian with inline storage (6 x dof).
using Matrix6J = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;

//! Base of every exception psofnn throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! A value given by the caller is invalid; Python sees ValueError.
class InvalidInputError : public Error {
 public:
  using Error::Error;
};

//! A valid request could not be carried out (IK did not converge, ...); Python sees RuntimeError.
class FailureError : public Error {
 public:
  using Error::Error;
};

//! A long call was stopped by its caller's keep-going hook (Ctrl-C); Python sees KeyboardInterrupt.
class InterruptedError : public Error {
 public:
  using Error::Error;
};

//! Memory for a sized object could not be allocated; the message names it and its size. Python
//! sees MemoryError.
class OutOfMemoryError : public Error {
 public:
  using Error::Error;
};

//! Runs allocate() and turns std::bad_alloc into OutOfMemoryError("<what>: cannot allocate <bytes>").
template <class F>
decltype(auto) allocating(std::string_view what, double bytes, F&& allocate);

//! One entry of an enum's name table. Each enum has one table, `constexpr Named<E> kNames[] = {...}`,
//! and every to_string / from_string of it reads that table.
template <typename T>
using Named = std::pair<const char*, T>;

//! The name of `value` in `table`, or "unknown" for a value the table does not hold.
template <typename T, std::size_t N>
constexpr const char* name_of(const Named<T> (&table)[N], T value);

//! The value `name` spells in `table`; throws InvalidInputError("<where>: must be one of <the names>,
//! got '<name>'") otherwise.
template <typename T, std::size_t N>
T value_of(const Named<T> (&table)[N], std::string_view name, std::string_view where);

//! The number `text` spells, in the one set of spellings every file accepts: decimal or scientific
//! notation with an optional sign (`3`, `-0.5`, `1e-3`, `+2.5E+2`), infinity as `.inf`, `inf` or
//! `infinity` (any case, optional sign), NaN as `.nan` or `nan` (any case); nullopt otherwise.
std::optional<double> parse_number(std::string_view text);

//! The shortest text that parse_number reads back to exactly `value`; infinity is `.inf` / `-.inf`,
//! NaN is `.nan`. Every number psofnn writes to a file goes through it.
std::string format_number(double value);

//! Formats a double the way error messages quote values.
std::string format_value(double value);

//! A joint vector the way descriptions print it, e.g. "0/0.3/-0.6".
std::string format_joints(const VectorJ& values);

//! Throws InvalidInputError("<where>: <what>, got <value>") unless ok. Nothing is allocated when ok.
void require(bool ok, std::string_view where, std::string_view what, double value);

//! Throws InvalidInputError("<where>: must be finite, got <value>") unless it is.
void require_finite(double value, std::string_view where);

//! Throws InvalidInputError naming where the first non-finite entry sits.
void require_finite(const Eigen::Ref<const Eigen::MatrixXd>& values, std::string_view where);

//! Throws InvalidInputError("<where>: must be finite and >= 0, got <value>") unless it is.
void require_nonnegative(double value, std::string_view where);

//! Throws InvalidInputError("<where>: must be finite and > 0, got <value>") unless it is.
void require_positive(double value, std::string_view where);

//! One finite, non-negative value per joint (`where[j]` names a bad one); an empty vector passes
//! when allow_empty (meaning "use the default").
void require_nonnegative_joints(const VectorJ& values, int dof, std::string_view where, bool allow_empty);

//! One finite, strictly positive value per joint (`where[j]` names a bad one); an empty vector passes
//! when allow_empty (meaning "use the default").
void require_positive_joints(const VectorJ& values, int dof, std::string_view where, bool allow_empty);

//! Throws InvalidInputError unless values has the expected length.
void require_size(Eigen::Index size, Eigen::Index expected, std::string_view where);

[[noreturn]] void throw_out_of_memory(std::string_view what, double bytes);

[[noreturn]] void throw_unknown_name(std::string_view where, std::string_view names, std::string_view name);

template <class F>
decltype(auto) allocating(std::string_view what, double bytes, F&& allocate) {
  try {
    return allocate();
  } catch (const std::bad_alloc&) {
    throw_out_of_memory(what, bytes);
  }
}

template <typename T, std::size_t N>
constexpr const char* name_of(const Named<T> (&table)[N], T value) {
  for (const auto& [name, v] : table) {
    if (v == value) return name;
  }
  return "unknown";
}

template <typename T, std::size_t N>
T value_of(const Named<T> (&table)[N], std::string_view name, std::string_view where) {
  for (const auto& [n, v] : table) {
    if (name == n) return v;
  }
  std::string names;
  for (const auto& entry : table) names += (names.empty() ? "" : ", ") + std::string(entry.first);
  throw_unknown_name(where, names, name);
}

}  // namespace psofnn
