// A seeded mutation fuzzer over the readers: robot files, URDFs and loop configs (the corpus seeds in
// tests/data/fuzz). Every mutated input must either load or raise InvalidInputError / FailureError;
// a loop config that loads also runs a few cycles. Any other exception, a crash (the sanitizer
// build runs this too) or a hang is a failure, reported with the seed and case that reproduce it:
//   PSOFNN_FUZZ_SEED=<seed> PSOFNN_FUZZ_CASES=<n> PSOFNN_FUZZ_ONLY=<case> test_fuzz
// A case running longer than PSOFNN_FUZZ_CASE_SECONDS (default 10) ends the program with exit code 1.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/robot_file.hpp"
#include "support.hpp"

using namespace psofnn;

namespace {

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* value = std::getenv(name);
  return value && *value ? std::strtoull(value, nullptr, 10) : fallback;
}

// Tokens that the readers treat specially: numbers at the edges, YAML structure, XML structure.
const std::vector<std::string> kTokens = {
    ".inf", "-.inf", ".nan", "nan", "1e308", "-1e308", "1e-320", "0", "-0", "-1", "2147483648", "9e15", "1e400",
    "true", "~", "null", "[", "]", "{", "}", ":", ": ", ", ", "- ", "\n", "\n  ", "\t", "&a ", "*a", "<<: *a",
    "!!binary ", "? ", "'", "\"", "#", "|", ">", "%", "\xff", "\xc3\xa9", std::string(1, '\0'), "[[[[[[[[",
    "{a: {a: {a: ", "links: []", "type: all", "joint: all", "steps: 10000000", "rules: 100000",
    "<link name=\"l1\"/>", "<joint name=\"j1\" type=\"fixed\">", "<parent link=\"l3\"/>", "<child link=\"l1\"/>",
    "<child link=\"base\"/>", "<mass value=\"-1\"/>", "<mass value=\"nan\"/>", "<inertia ixx=\"inf\"/>", "</robot>",
    "<!--", "-->", "<![CDATA[", "<a><a><a><a>", "/>", "=\"", "&amp;", "&#0;", "type=\"floating\"", "xyz=\"1e308 0 0\""};

// One random edit of `text`.
void mutate(std::string& text, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return n ? static_cast<std::size_t>(rng() % n) : 0; };
  const std::size_t at = pick(text.size() + 1);
  switch (rng() % 8) {
    case 0:  // flip a byte
      if (!text.empty()) text[pick(text.size())] ^= static_cast<char>(1u << (rng() % 8));
      break;
    case 1:  // insert a token
    case 2:
      text.insert(at, kTokens[pick(kTokens.size())]);
      break;
    case 3: {  // delete a range
      const std::size_t n = std::min<std::size_t>(text.size() - std::min(at, text.size()), 1 + pick(40));
      text.erase(std::min(at, text.size()), n);
      break;
    }
    case 4: {  // duplicate a line (duplicate keys, repeated elements)
      const std::size_t begin = text.rfind('\n', at == 0 ? 0 : at - 1);
      const std::size_t start = begin == std::string::npos ? 0 : begin + 1;
      const std::size_t end = text.find('\n', start);
      const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start + 1);
      text.insert(start, line);
      break;
    }
    case 5: {  // replace a number by an extreme one
      const std::size_t digit = text.find_first_of("0123456789", at);
      if (digit == std::string::npos) break;
      const std::size_t end = text.find_first_not_of("0123456789.e-+", digit);
      text.replace(digit, (end == std::string::npos ? text.size() : end) - digit, kTokens[pick(12)]);
      break;
    }
    case 6: {  // move a chunk elsewhere
      const std::size_t n = std::min<std::size_t>(text.size() - std::min(at, text.size()), 1 + pick(80));
      const std::string chunk = text.substr(std::min(at, text.size()), n);
      text.erase(std::min(at, text.size()), n);
      text.insert(pick(text.size() + 1), chunk);
      break;
    }
    default:  // truncate
      text.resize(at);
      break;
  }
}

// The case being run, written out by the crash handler.
char g_case[160] = "";

void report_crash(int signal) {
  const char prefix[] = "\nfuzz: crashed on ";
  (void)!::write(2, prefix, sizeof prefix - 1);
  (void)!::write(2, g_case, std::strlen(g_case));
  (void)!::write(2, "\n", 1);
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

// The per-case time limit: SIGALRM ends the program naming the case, so that a hang fails the
// test at once instead of stalling CI until its global timeout.
char g_hang[256] = "";

void report_hang(int) {
  (void)!::write(2, g_hang, std::strlen(g_hang));
  ::_exit(1);
}

// Starts the limit for the case described in g_case (0 seconds: no limit).
void limit_case(unsigned seconds) {
  std::snprintf(g_hang, sizeof g_hang, "\nfuzz: ran longer than %u s on %s\n", seconds, g_case);
  std::signal(SIGALRM, report_hang);
  ::alarm(seconds);
}

enum class Format { Robot, Urdf, LoopConfig };

struct Seed {
  const char* file;
  Format format;
};

// Loads one input; only the library's documented errors may escape.
void load(const std::string& text, Format format, const std::string& dir) {
  switch (format) {
    case Format::Robot:
      (void)io::parse_robot(text, "fuzz.yaml");
      break;
    case Format::Urdf:
      (void)io::parse_urdf(text, "base", "tool", "fuzz.urdf");
      break;
    case Format::LoopConfig: {
      io::LoopConfig config = io::parse_loop_config(text, dir, {psofnn::testing::preset_dir()}, "fuzz.yaml");
      // A short run: the log is sized by steps, and the point here is the readers.
      config.options.steps = std::min(config.options.steps, 50);
      config.make_loop()->run(50);
      break;
    }
  }
}

}  // namespace

TEST(Fuzz, MutatedRobotFilesUrdfsAndLoopConfigsNeverCrash) {
  const std::uint64_t seed = env_or("PSOFNN_FUZZ_SEED", 20261215);
  const std::uint64_t cases = env_or("PSOFNN_FUZZ_CASES", 5000);
  const std::uint64_t only = env_or("PSOFNN_FUZZ_ONLY", ~std::uint64_t{0});
  const auto case_seconds = static_cast<unsigned>(std::min<std::uint64_t>(env_or("PSOFNN_FUZZ_CASE_SECONDS", 10), 86400));
  const Seed seeds[] = {{"robot_paper3.yaml", Format::Robot}, {"arm.urdf", Format::Urdf},
                        {"loop_pid.yaml", Format::LoopConfig}, {"loop_fnn.yaml", Format::LoopConfig},
                        {"loop_ct.yaml", Format::LoopConfig},  {"loop_inline.yaml", Format::LoopConfig}};
  const std::string dir = psofnn::testing::data_path("fuzz");
  std::vector<std::string> corpus;
  for (const Seed& s : seeds) corpus.push_back(io::read_file(dir + "/" + s.file, "fuzz seed"));
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGABRT, SIGILL}) std::signal(sig, report_crash);
  std::uint64_t accepted = 0, rejected = 0;
  for (std::uint64_t c = 0; c < cases; ++c) {
    if (only != ~std::uint64_t{0} && c != only) continue;
    const std::size_t which = c % corpus.size();
    std::mt19937_64 rng(seed ^ (0x9E3779B97F4A7C15ull * (c + 1)));
    std::string text = corpus[which];
    for (int edits = 1 + static_cast<int>(rng() % 4); edits > 0; --edits) mutate(text, rng);
    std::snprintf(g_case, sizeof g_case, "PSOFNN_FUZZ_SEED=%llu PSOFNN_FUZZ_ONLY=%llu (mutated %s)",
                  static_cast<unsigned long long>(seed), static_cast<unsigned long long>(c), seeds[which].file);
    limit_case(case_seconds);
    try {
      load(text, seeds[which].format, dir);
      ++accepted;
    } catch (const InvalidInputError& e) {
      ++rejected;
      ASSERT_GT(std::strlen(e.what()), 0u) << g_case;
    } catch (const FailureError&) {
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << g_case << ": unexpected " << typeid(e).name() << ": " << e.what();
    }
  }
  limit_case(0);
  std::signal(SIGSEGV, SIG_DFL);
  std::printf("fuzz: %llu cases, %llu loaded, %llu rejected\n", static_cast<unsigned long long>(cases),
              static_cast<unsigned long long>(accepted), static_cast<unsigned long long>(rejected));
  if (only == ~std::uint64_t{0}) {
    EXPECT_GT(accepted, cases / 100) << "the mutations should leave some inputs valid";
    EXPECT_GT(rejected, cases / 20);
  }
}

// The time limit turns a hang into a failure that names the case.
TEST(Fuzz, ACaseThatHangsFailsNamingIt) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        std::snprintf(g_case, sizeof g_case, "PSOFNN_FUZZ_SEED=1 PSOFNN_FUZZ_ONLY=2 (mutated arm.urdf)");
        limit_case(1);
        for (;;) ::pause();
      },
      ::testing::ExitedWithCode(1), "fuzz: ran longer than 1 s on PSOFNN_FUZZ_SEED=1 PSOFNN_FUZZ_ONLY=2");
}
