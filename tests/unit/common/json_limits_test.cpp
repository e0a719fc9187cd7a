// The one JSON reading path: numbers out of the double range, nesting depth, duplicate keys,
// NUL in keys, size, and only regular files (FIFO, /dev/zero, directories refused).
#include "imp/common/input_limits.hpp"
#include "imp/common/json_config.hpp"
#include "imp/common/regular_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <functional>

namespace imp::config {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string temp_path(const std::string& name) {
  return testing::TempDir() + "/json_limits_" + std::to_string(::getpid()) + "_" + name;
}

TEST(JsonLimits, NumberOutOfDoubleRangeNamesFileAndField) {
  const std::string e =
      error_of([] { parse_json_text(R"({"timing": {"steps": 10, "control_period": 1e309}})", "s.json"); });
  EXPECT_EQ(e.rfind("s.json: $.timing.control_period: number overflow", 0), 0u) << e;
  EXPECT_NE(e.find("1e309"), std::string::npos) << e;
  const std::string in_array = error_of([] { parse_json_text("[1, 2, -1e400]", "a.json"); });
  EXPECT_EQ(in_array.rfind("a.json: $[2]: number overflow", 0), 0u) << in_array;
  // A 400-digit integer does not fit either.
  const std::string digits = error_of([] { parse_json_text("[" + std::string(400, '9') + "]", "d"); });
  EXPECT_NE(digits.find("number overflow"), std::string::npos) << digits;
}

TEST(JsonLimits, DeepNestingRejectedBeforeRecursion) {
  // 200000 levels overflowed the stack before the limit existed.
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  const std::string e = error_of([&] { parse_json_text(deep, "deep.json"); });
  EXPECT_NE(e.find("deep.json: $[0][0]"), std::string::npos) << e;
  EXPECT_NE(e.find("nested deeper than 64 levels"), std::string::npos) << e;
  const std::string objects = error_of([] {
    std::string t;
    for (int i = 0; i < 100; ++i) t += "{\"a\":";
    t += "1" + std::string(100, '}');
    parse_json_text(t, "o.json");
  });
  EXPECT_NE(objects.find("nested deeper than 64 levels"), std::string::npos) << objects;
  // Exactly at the limit is accepted.
  const std::size_t d = limits::kMaxJsonDepth;
  EXPECT_NO_THROW(parse_json_text(std::string(d, '[') + std::string(d, ']'), "ok"));
  EXPECT_NE(error_of([&] { parse_json_text(std::string(d + 1, '[') + std::string(d + 1, ']'), "x"); }),
            "(no error)");
}

TEST(JsonLimits, DuplicateKeysRejectedNamingTheKey) {
  const std::string e =
      error_of([] { parse_json_text(R"({"a": {"kp": 1, "kd": 2, "kp": 3}})", "g.json"); });
  EXPECT_EQ(e, "g.json: $.a.kp: duplicate key 'kp' (each key may appear once in an object)");
  // The same key in two different objects is fine.
  EXPECT_NO_THROW(parse_json_text(R"([{"kp": 1}, {"kp": 2}, {"x": {"kp": 3}}])", "ok"));
}

TEST(JsonLimits, NulInKeyRejected) {
  const std::string e = error_of([] { parse_json_text(R"({"name\u0000x": 1})", "n.json"); });
  EXPECT_EQ(e, "n.json: $.name\\x00x: a key holds a NUL character (\\u0000)");
}

TEST(JsonLimits, SyntaxErrorSaysWhere) {
  const std::string e = error_of([] { parse_json_text(R"({"a": [1, 2, }])", "x.json"); });
  EXPECT_EQ(e.rfind("x.json: not valid JSON (at byte 14, in $.a[2])", 0), 0u) << e;
}

TEST(JsonLimits, TextTooLarge) {
  const std::string big(limits::kMaxJsonFileBytes + 1, ' ');
  EXPECT_NE(error_of([&] { parse_json_text(big, "big"); }).find("big: too large"),
            std::string::npos);
}

TEST(RegularFile, FifoDeviceAndDirectoryRefused) {
  const std::string fifo = temp_path("fifo");
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Before: opening the FIFO blocked until a writer came (no writer ever does).
  EXPECT_EQ(error_of([&] { load_json_file(fifo); }), fifo + ": not a regular file (a FIFO)");
  ::unlink(fifo.c_str());
  EXPECT_EQ(error_of([] { load_json_file("/dev/zero"); }),
            "/dev/zero: not a regular file (a character device)");
  EXPECT_EQ(error_of([] { load_json_file("/tmp"); }), "/tmp: not a regular file (a directory)");
  EXPECT_EQ(error_of([] { load_json_file("/nonexistent/x.json"); }),
            "/nonexistent/x.json: cannot open file");
  EXPECT_EQ(files::regular_file_check("/dev/zero"),
            "/dev/zero is not a regular file (a character device)");
  EXPECT_EQ(files::regular_file_check("/nonexistent"), "File does not exist: /nonexistent");
}

TEST(RegularFile, SizeLimit) {
  const std::string path = temp_path("size.json");
  { std::ofstream(path) << "[" << std::string(100, ' ') << "]"; }
  EXPECT_EQ(files::read_regular_file(path, 102).size(), 102u);
  EXPECT_EQ(error_of([&] { files::read_regular_file(path, 101); }),
            path + ": too large (102 bytes, at most 101)");
  std::remove(path.c_str());
}

TEST(RegularFile, ReadsAFileWithItsContent) {
  const std::string path = temp_path("ok.json");
  { std::ofstream(path) << R"({"a": [1, 2.5, "x"]})"; }
  const nlohmann::json j = load_json_file(path);
  EXPECT_EQ(j.at("a").at(1).get<double>(), 2.5);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace imp::config
