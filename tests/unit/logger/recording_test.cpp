// The recording (docs/logger.md) without DDS: encoding of the IDL types, rotation by size and
// keep count, reading back (also a rotated set), skipping a truncated last line, log filters
// and the one-line format.
#include "imp/logger/recording.hpp"
#include "imp/logger/log_format.hpp"
#include "imp/logger/msg_json.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

namespace fs = std::filesystem;
using namespace imp::logger;

namespace {

/// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("imp-recording-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string str() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

imp::msg::LogRecord log_record(const std::string& level, const std::string& message,
                               std::int64_t time_ns = 1'700'000'000'123'456'789) {
  imp::msg::LogRecord r;
  r.service("physics");
  r.service_id("physics-a-1");
  r.host("a");
  r.pid(1);
  r.level(level);
  r.time_ns(time_ns);
  r.message(message);
  return r;
}

Record record(int i) {
  return Record{1000 + i, "imp/log", to_json(log_record("info", "message " + std::to_string(i)))};
}

std::set<std::string> names(const std::string& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

}  // namespace

TEST(MsgJson, EveryFieldOfTheTypeSequencesAsArrays) {
  imp::msg::Trajectory t;
  t.trajectory_id("abc");
  t.control_period(0.01);
  t.steps(1);
  t.joints(2);
  t.q_target({0.1, 0.2, 0.3, 0.4});
  t.partner(2);
  t.partner_force({1, 2, 3, 4, 5, 6});
  const nlohmann::json j = to_json(t);
  EXPECT_EQ(j.size(), 11u);
  EXPECT_EQ(j.at("trajectory_id"), "abc");
  EXPECT_EQ(j.at("q_target"), nlohmann::json({0.1, 0.2, 0.3, 0.4}));
  EXPECT_TRUE(j.at("partner_position").is_array());
  EXPECT_EQ(j.at("partner"), 2);

  imp::msg::ServiceStatus s;
  s.completed(std::numeric_limits<std::uint64_t>::max());
  s.time_ns(-5);
  const nlohmann::json js = to_json(s);
  EXPECT_EQ(js.size(), 11u);
  EXPECT_EQ(js.at("completed").get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(js.at("time_ns").get<std::int64_t>(), -5);

  EXPECT_EQ(to_json(imp::msg::Scene{}).size(), 2u);
  EXPECT_EQ(to_json(imp::msg::Policy{}).size(), 2u);
  EXPECT_EQ(to_json(imp::msg::TrajectoryRequest{}).size(), 3u);
  imp::msg::EpisodeRequest req;
  imp::msg::CandidateRequest c;
  c.candidate(7);
  c.weights({0.5, -0.5});
  c.chain(3);
  c.chain_beat(-std::numeric_limits<double>::infinity());
  c.chain_maximize(true);
  req.candidates({c, c});
  req.answer_whole(true);
  const nlohmann::json jr = to_json(req);
  EXPECT_EQ(jr.size(), 12u);
  EXPECT_EQ(jr.at("answer_whole"), true);
  EXPECT_EQ(jr.at("candidates").size(), 2u);
  EXPECT_EQ(jr.at("candidates")[1].at("weights"), nlohmann::json({0.5, -0.5}));
  EXPECT_EQ(jr.at("candidates")[1].size(), 6u);
  EXPECT_EQ(jr.at("candidates")[1].at("chain"), 3);
  EXPECT_EQ(jr.at("candidates")[1].at("chain_beat").dump(), "null");  // JSON has no infinity
  EXPECT_EQ(jr.at("candidates")[1].at("chain_maximize"), true);
  imp::msg::EpisodeResult res;
  res.results().resize(2);
  const nlohmann::json jres = to_json(res);
  EXPECT_EQ(jres.size(), 5u);
  ASSERT_EQ(jres.at("results").size(), 2u);
  EXPECT_EQ(jres.at("results")[1].size(), 8u);
  EXPECT_EQ(jres.at("results")[1].at("summary").size(), 10u);  // typed, not a JSON string
  EXPECT_EQ(to_json(imp::msg::LearnerProgress{}).size(), 11u);
  EXPECT_EQ(to_json(imp::msg::LogRecord{}).size(), 8u);
}

TEST(MsgJson, LogEntryRoundTripsAndBadSamplesNameTheField) {
  const auto r = log_record("warning", "hello");
  const LogEntry e = log_entry_from_json(to_json(r));
  EXPECT_EQ(e.service, "physics");
  EXPECT_EQ(e.service_id, "physics-a-1");
  EXPECT_EQ(e.level, "warning");
  EXPECT_EQ(e.time_ns, r.time_ns());
  EXPECT_EQ(e.message, "hello");
  nlohmann::json bad = to_json(r);
  bad.erase("host");
  try {
    log_entry_from_json(bad);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("host"), std::string::npos) << err.what();
  }
  bad = to_json(r);
  bad["pid"] = "x";
  EXPECT_THROW(log_entry_from_json(bad), std::invalid_argument);
}

TEST(Recording, EncodesOneLineWithNonFiniteAsNullAndBadUtf8Replaced) {
  imp::msg::EpisodeResult res;
  res.results().resize(1);
  res.results()[0].value(std::numeric_limits<double>::quiet_NaN());
  res.results()[0].message("bad \xff byte\nsecond line");
  const std::string line = encode_record({42, "imp/episode/result", to_json(res)});
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j.at("t"), 42);
  EXPECT_EQ(j.at("topic"), "imp/episode/result");
  const auto& answer = j.at("sample").at("results").at(0);
  EXPECT_TRUE(answer.at("value").is_null());
  EXPECT_NE(answer.at("message").get<std::string>().find("\xef\xbf\xbd"), std::string::npos);
}

TEST(Recording, StemIsTimestamped) {
  const std::string stem = recording_stem(1'700'000'000'000'000'000);
  ASSERT_EQ(stem.size(), std::string("imp-YYYYMMDD-HHMMSS").size());
  EXPECT_EQ(stem.substr(0, 4), "imp-");
  EXPECT_EQ(stem[12], '-');
}

TEST(Recording, WritesAndReadsBackIdentically) {
  TempDir dir;
  std::vector<Record> written;
  std::string path;
  {
    RecordingWriter w({dir.str(), 1 << 20, 10}, "imp-20240101-000000");
    path = w.path();
    EXPECT_EQ(path, dir.file("imp-20240101-000000.jsonl"));
    for (int i = 0; i < 20; ++i) {
      written.push_back(record(i));
      w.write(written.back());
    }
    imp::msg::Trajectory t;
    t.q_target({1.5, -2.25});
    written.push_back({7, "imp/trajectory", to_json(t)});
    w.write(written.back());
    EXPECT_EQ(w.records(), 21u);
  }
  std::vector<std::string> warnings;
  EXPECT_EQ(read_recording({path}, &warnings), written);
  EXPECT_TRUE(warnings.empty());
}

TEST(Recording, RotatesBySizeAndKeepsAtMostKeepFiles) {
  TempDir dir;
  const std::string stem = "imp-20240101-000000";
  const std::size_t line = encode_record(record(10)).size() + 1;
  // Three records per file; 20 records make 7 files, of which 4 are kept.
  RecordingWriter w({dir.str(), 3 * line, 4}, stem);
  for (int i = 10; i < 30; ++i) w.write(record(i));
  w.flush();
  EXPECT_EQ(w.rotations(), 6u);
  EXPECT_EQ(w.path(), dir.file(stem + ".jsonl"));
  EXPECT_EQ(names(dir.str()), (std::set<std::string>{stem + ".jsonl", stem + ".1.jsonl",
                                                     stem + ".2.jsonl", stem + ".3.jsonl"}));
  for (const auto& f : fs::directory_iterator(dir.str())) {
    EXPECT_LE(fs::file_size(f.path()), 3 * line) << f.path();
  }

  // The set, oldest first, from any of its files; it holds the last 3 + 3 + 3 + 2 records.
  const auto set = recording_set(dir.file(stem + ".2.jsonl"));
  ASSERT_EQ(set.size(), 4u);
  EXPECT_EQ(fs::path(set[0]).filename(), stem + ".3.jsonl");
  EXPECT_EQ(fs::path(set[3]).filename(), stem + ".jsonl");
  const auto records = read_recording(set);
  ASSERT_EQ(records.size(), 11u);
  for (std::size_t i = 0; i < records.size(); ++i) EXPECT_EQ(records[i], record(19 + int(i)));
  // The active file alone holds the newest two.
  EXPECT_EQ(read_recording({w.path()}).size(), 2u);
}

TEST(Recording, KeepOneTruncatesToTheActiveFileAndBigLinesStillGoIn) {
  TempDir dir;
  RecordingWriter w({dir.str(), 10, 1}, "imp-x");  // every line is bigger than max_bytes
  for (int i = 0; i < 3; ++i) w.write(record(i));
  w.flush();
  EXPECT_EQ(names(dir.str()), std::set<std::string>{"imp-x.jsonl"});
  const auto records = read_recording({w.path()});
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0], record(2));
}

TEST(Recording, AppendsToAnExistingFileAndCountsItsSize) {
  TempDir dir;
  const std::size_t line = encode_record(record(0)).size() + 1;
  {
    RecordingWriter w({dir.str(), 2 * line, 3}, "imp-y");
    w.write(record(0));
  }
  RecordingWriter w({dir.str(), 2 * line, 3}, "imp-y");
  w.write(record(1));
  w.write(record(2));  // would pass 2 lines: rotates
  w.flush();
  EXPECT_EQ(w.rotations(), 1u);
  EXPECT_EQ(read_recording(recording_set(w.path())),
            (std::vector<Record>{record(0), record(1), record(2)}));
}

TEST(Recording, RejectsBadOptionsAndUncreatableDirectories) {
  TempDir dir;
  EXPECT_THROW(RecordingWriter({dir.str(), 0, 1}), std::invalid_argument);
  EXPECT_THROW(RecordingWriter({dir.str(), 10, 0}), std::invalid_argument);
  std::ofstream(dir.file("plain")) << "x";
  try {
    RecordingWriter w({dir.file("plain") + "/sub", 10, 1});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("plain/sub"), std::string::npos) << e.what();
  }
}

TEST(Recording, TruncatedLastLineIsSkippedWithAWarning) {
  TempDir dir;
  std::string path;
  {
    RecordingWriter w({dir.str(), 1 << 20, 2}, "imp-z");
    path = w.path();
    w.write(record(0));
    w.write(record(1));
  }
  {
    std::ofstream out(path, std::ios::app | std::ios::binary);
    const std::string cut = encode_record(record(2));
    out << cut.substr(0, cut.size() / 2);  // a crash in the middle of a line
  }
  std::vector<std::string> warnings;
  const auto records = read_recording({path}, &warnings);
  EXPECT_EQ(records, (std::vector<Record>{record(0), record(1)}));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find(path + ":3:"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("truncated"), std::string::npos) << warnings[0];
}

TEST(Recording, LinesThatAreNotRecordsAndMissingFilesAreSkippedWithWarnings) {
  TempDir dir;
  const std::string path = dir.file("odd.jsonl");
  {
    std::ofstream out(path);
    out << encode_record(record(0)) << "\n"
        << "\n"
        << "garbage\n"
        << R"({"t": "late", "topic": "imp/log", "sample": {}})"
        << "\n"
        << R"([1, 2])"
        << "\n"
        << encode_record(record(1)) << "\n";
  }
  RecordingReader reader(std::vector<std::string>{dir.file("missing.jsonl"), path});
  std::vector<Record> got;
  Record r;
  while (reader.next(r)) got.push_back(r);
  EXPECT_EQ(got, (std::vector<Record>{record(0), record(1)}));
  ASSERT_EQ(reader.warnings().size(), 4u);
  EXPECT_NE(reader.warnings()[0].find("missing.jsonl"), std::string::npos);
  EXPECT_NE(reader.warnings()[1].find(":3: not JSON"), std::string::npos) << reader.warnings()[1];
}

TEST(LogFormat, LevelsRankWithSpdlogSpellings) {
  EXPECT_EQ(level_rank("trace"), 0);
  EXPECT_EQ(level_rank("WARN"), 3);
  EXPECT_EQ(level_rank("warning"), 3);
  EXPECT_EQ(level_rank("err"), 4);
  EXPECT_EQ(level_rank("critical"), 5);
  EXPECT_EQ(level_rank("loud"), -1);
  EXPECT_EQ(level_label("warning"), "WARN");
  EXPECT_EQ(level_label("loud"), "LOUD");
}

TEST(LogFormat, FilterByServiceHostIdAndMinimumLevel) {
  LogEntry e = to_log_entry(log_record("info", "m"));
  EXPECT_TRUE(LogFilter{}.matches(e));
  EXPECT_TRUE((LogFilter{"physics", "", "", ""}.matches(e)));
  EXPECT_FALSE((LogFilter{"learner", "", "", ""}.matches(e)));
  EXPECT_TRUE((LogFilter{"", "a", "", ""}.matches(e)));
  EXPECT_FALSE((LogFilter{"", "b", "", ""}.matches(e)));
  EXPECT_TRUE((LogFilter{"", "", "physics-a-1", ""}.matches(e)));
  EXPECT_FALSE((LogFilter{"", "", "physics-a-2", ""}.matches(e)));
  EXPECT_TRUE((LogFilter{"", "", "", "debug"}.matches(e)));
  EXPECT_TRUE((LogFilter{"", "", "", "info"}.matches(e)));
  EXPECT_FALSE((LogFilter{"", "", "", "warn"}.matches(e)));
  e.level = "warning";
  EXPECT_TRUE((LogFilter{"", "", "", "warn"}.matches(e)));
  EXPECT_FALSE((LogFilter{"", "", "", "error"}.matches(e)));
  e.level = "loud";  // unknown levels are shown
  EXPECT_TRUE((LogFilter{"", "", "", "critical"}.matches(e)));
  EXPECT_THROW((LogFilter{"", "", "", "loud"}.validate()), std::invalid_argument);
  EXPECT_NO_THROW((LogFilter{"", "", "", "warning"}.validate()));
}

TEST(LogFormat, OneHumanLine) {
  // 2023-11-14 22:13:20.123456789 UTC
  const LogEntry e = to_log_entry(log_record("info", "episode done"));
  EXPECT_EQ(format_log_line(e, TimeZone::utc), "22:13:20.123 INFO  physics-a-1@a: episode done");
  LogEntry w = e;
  w.level = "warning";
  EXPECT_EQ(format_log_line(w, TimeZone::utc), "22:13:20.123 WARN  physics-a-1@a: episode done");
  w.level = "critical";
  EXPECT_EQ(format_log_line(w, TimeZone::utc), "22:13:20.123 CRITICAL physics-a-1@a: episode done");
  EXPECT_EQ(format_clock(-1, TimeZone::utc), "23:59:59.999");
  EXPECT_EQ(format_clock(0, TimeZone::utc), "00:00:00.000");
}

// The JSON-lines writer on a full disk (its file a link to /dev/full, which answers every
// write with ENOSPC): an error naming the file and the reason, at the first write or flush
// that reaches the kernel.
TEST(Recording, FullDiskIsAnErrorNamingTheFileAndTheReason) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  TempDir dir;
  fs::create_symlink("/dev/full", dir.file("full.jsonl"));
  try {
    RecordingWriter w(RecordingOptions{dir.str(), 64ull << 20, 10}, "full");
    for (int i = 0; i < 100000; ++i) w.write(record(i));
    w.flush();
    FAIL() << "100000 records written to /dev/full without an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("full.jsonl"), std::string::npos) << what;
    EXPECT_NE(what.find("No space left on device"), std::string::npos) << what;
  }
}
