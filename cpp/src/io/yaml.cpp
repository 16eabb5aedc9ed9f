#include "psofnn/io/yaml.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace psofnn::io {

namespace {

// Length of the valid UTF-8 sequence starting at text[i], or 0.
std::size_t utf8_length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c >= 0xE0 && c <= 0xEF) n = 3;
  else if (c >= 0xF0 && c <= 0xF4) n = 4;
  else return 0;
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  }
  // Overlong three/four-byte forms, surrogates and code points past U+10FFFF.
  if ((c == 0xE0 && byte(i + 1) < 0xA0) || (c == 0xED && byte(i + 1) > 0x9F) || (c == 0xF0 && byte(i + 1) < 0x90) ||
      (c == 0xF4 && byte(i + 1) > 0x8F)) {
    return 0;
  }
  return n;
}

}  // namespace

std::string printable(std::string_view text) {
  constexpr std::size_t kMaxQuoted = 200;
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (out.size() >= kMaxQuoted) return out + "...";
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = c >= 0x80 ? utf8_length(text, i) : 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
      ++i;
    }
  }
  return out;
}

namespace {

std::string file_where(const std::string& path, std::string_view what) {
  return std::string(what) + " '" + printable(path) + "'";
}

// Reads a regular file in chunks, passing each to `chunk`; `info` is the file's stat before the first.
void read_regular_file(const std::string& path, std::string_view what,
                       const std::function<void(const struct stat& info)>& opened,
                       const std::function<void(std::string_view)>& chunk) {
  const std::string where = file_where(path, what);
  if (path.find('\0') != std::string::npos) throw InvalidInputError(where + ": the path contains a NUL byte");
  if (path.empty()) throw InvalidInputError(std::string(what) + ": the path is empty");
  // Non-blocking open, so that a FIFO without a writer cannot hang us before the type check.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InvalidInputError(where + ": cannot be opened (" + std::strerror(errno) + ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0) throw InvalidInputError(where + ": cannot be opened (" + std::strerror(errno) + ")");
  if (!S_ISREG(info.st_mode)) {
    throw InvalidInputError(where + ": is not a regular file (" +
                            (S_ISDIR(info.st_mode)    ? "a directory"
                             : S_ISFIFO(info.st_mode) ? "a FIFO"
                             : S_ISCHR(info.st_mode)  ? "a character device"
                             : S_ISBLK(info.st_mode)  ? "a block device"
                             : S_ISSOCK(info.st_mode) ? "a socket"
                                                      : "not a file") +
                            ")");
  }
  opened(info);
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InvalidInputError(where + ": cannot be read (" + std::strerror(errno) + ")");
    }
    if (n == 0) return;
    chunk(std::string_view(buffer, static_cast<std::size_t>(n)));
  }
}

}  // namespace

std::string read_file(const std::string& path, std::string_view what) {
  const std::string too_large =
      file_where(path, what) + ": is larger than the limit of " + std::to_string(kMaxFileBytes >> 20) + " MiB";
  std::string text;
  read_regular_file(
      path, what,
      [&](const struct stat& info) {
        if (static_cast<std::uintmax_t>(info.st_size) > kMaxFileBytes) throw InvalidInputError(too_large);
      },
      [&](std::string_view chunk) {
        if (text.size() + chunk.size() > kMaxFileBytes) throw InvalidInputError(too_large);
        text.append(chunk);
      });
  return text;
}

void read_file_chunks(const std::string& path, std::string_view what,
                      const std::function<void(std::string_view)>& chunk) {
  read_regular_file(path, what, [](const struct stat&) {}, chunk);
}

void write_file(const std::string& path, std::string_view text, std::string_view what) {
  const std::string where = std::string(what) + ": cannot write '" + printable(path) + "'";
  if (path.find('\0') != std::string::npos) throw InvalidInputError(where + " (the path contains a NUL byte)");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InvalidInputError(where);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out.flush()) throw InvalidInputError(where + " (the write failed)");
}

YAML::Node parse_yaml(std::string_view text, std::string_view source) {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw InvalidInputError(printable(source) + ": invalid YAML: " + printable(e.what()));
  }
}

std::string emit_yaml(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return std::string(out.c_str()) + "\n";
}

YAML::Node number_node(double value) { return YAML::Node(format_number(value)); }

YAML::Node list_node(const Eigen::Ref<const Eigen::VectorXd>& values) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < values.size(); ++i) list.push_back(format_number(values[i]));
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

// ---- Key ----------------------------------------------------------------------------------------

bool Key::has(std::string_view key) const { return (*this)[key].defined(); }

Key Key::operator[](std::string_view key) const {
  std::string path = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  if (!is_map()) return {YAML::Node(YAML::NodeType::Undefined), std::move(path)};
  const YAML::Node& map = node_;  // the const subscript never inserts
  return {map[std::string(key)], std::move(path)};
}

Key Key::at(std::size_t i) const {
  std::string path = path_ + "[" + std::to_string(i) + "]";
  if (!defined() || !node_.IsSequence() || i >= node_.size()) return {YAML::Node(YAML::NodeType::Undefined), path};
  const YAML::Node& list = node_;
  return {list[i], std::move(path)};
}

std::string Key::location() const { return path_.empty() ? std::string("<top level>") : printable(path_); }

void Key::fail(std::string_view what) const { throw InvalidInputError(location() + ": " + std::string(what)); }

Key Key::required(std::string_view key) const {
  if (!has(key)) (*this)[key].fail("missing required key");
  return (*this)[key];
}

namespace {

std::string kind_of(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  return "'" + printable(node.Scalar()) + "'";
}

}  // namespace

void Key::map(const std::vector<std::string_view>& known) const {
  if (!is_map()) fail("must be a mapping, got " + kind_of(node_));
  std::vector<std::string> seen;
  for (const auto& item : node_) {
    if (!item.first.IsScalar()) fail("keys must be plain names, got " + kind_of(item.first));
    const std::string key = item.first.Scalar();
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) (*this)[key].fail("duplicate key");
    seen.push_back(key);
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const auto& k : known) list += std::string(list.empty() ? "" : ", ") + std::string(k);
      (*this)[key].fail("unknown key (known: " + list + ")");
    }
  }
}

void Key::sequence() const {
  if (!defined() || !node_.IsSequence()) fail("must be a list, got " + kind_of(node_));
}

std::string Key::text() const {
  if (!is_scalar()) fail("must be a scalar, got " + kind_of(node_));
  return node_.Scalar();
}

double Key::number() const {
  const std::string s = text();
  const std::optional<double> value = parse_number(s);
  if (!value) fail("must be a number, got '" + printable(s) + "'");
  return *value;
}

long long Key::integer() const {
  const double v = number();
  if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 9.0e15) {
    fail("must be an integer, got " + printable(text()));
  }
  return static_cast<long long>(v);
}

int Key::small_integer() const {
  const long long v = integer();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    fail("must fit a 32-bit integer, got " + printable(text()));
  }
  return static_cast<int>(v);
}

bool Key::boolean() const {
  const std::string s = text();
  bool value = false;
  if (!YAML::convert<bool>::decode(node_, value)) fail("must be true or false, got '" + printable(s) + "'");
  return value;
}

std::uint64_t Key::seed() const {
  const long long v = integer();
  if (v < 0) fail("must be >= 0, got " + printable(text()));
  return static_cast<std::uint64_t>(v);
}

VectorJ Key::joints(int dof) const {
  if (is_scalar()) return VectorJ::Constant(dof, number());
  sequence();
  if (size() != static_cast<std::size_t>(dof)) {
    fail("must have " + std::to_string(dof) + " entries (one per joint), got " + std::to_string(size()));
  }
  VectorJ v(dof);
  for (int j = 0; j < dof; ++j) v[j] = at(j).number();
  return v;
}

Eigen::VectorXd Key::vector() const {
  sequence();
  if (size() < 1 || size() > static_cast<std::size_t>(kMaxDof)) {
    fail("must have 1 to " + std::to_string(kMaxDof) + " entries, got " + std::to_string(size()));
  }
  return number_list(kMaxDof);
}

Eigen::VectorXd Key::numbers(std::size_t count) const {
  sequence();
  if (size() != count) fail("must be a list of " + std::to_string(count) + " numbers, got " + std::to_string(size()) + " entries");
  return number_list(count);
}

Eigen::VectorXd Key::number_list(std::size_t max_size) const {
  sequence();
  if (size() > max_size) fail("must have at most " + std::to_string(max_size) + " entries, got " + std::to_string(size()));
  Eigen::VectorXd v(static_cast<Eigen::Index>(size()));
  for (std::size_t i = 0; i < size(); ++i) v[static_cast<Eigen::Index>(i)] = at(i).number();
  return v;
}

}  // namespace psofnn::io
