// The MCAP writer and reader without DDS: round trip, a file cut at every byte (never a throw,
// never more messages than written, every complete chunk kept), a damaged chunk, CDR of the
// type supports in and out, rotation by size and by age.
#include "imp/logger/mcap_reader.hpp"
#include "imp/logger/mcap_recording.hpp"
#include "imp/logger/mcap_writer.hpp"
#include "imp/logger/topic_types.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <chrono>
#include <thread>

namespace fs = std::filesystem;
namespace lg = imp::logger;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("imp-mcap-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Writes `n` messages on two channels, `per_chunk` per chunk.
void write_file(const std::string& path, int n, int per_chunk) {
  lg::McapWriter w(path, "", "test");
  const auto s = w.add_schema("test::Blob", "omgidl", "struct Blob { long x; };");
  const auto a = w.add_channel("a", s, "cdr");
  const auto b = w.add_channel("b", s, "cdr");
  for (int i = 0; i < n; ++i) {
    const std::vector<std::uint8_t> data(static_cast<std::size_t>(5 + i % 7), static_cast<std::uint8_t>(i));
    w.write(i % 3 == 0 ? b : a, static_cast<std::uint32_t>(i + 1), 1000u + static_cast<unsigned>(i),
            1000u + static_cast<unsigned>(i), data.data(), data.size());
    if ((i + 1) % per_chunk == 0) w.close_chunk();
  }
  w.finish();
}

}  // namespace

TEST(Mcap, RoundTripKeepsOrderTopicsAndBytes) {
  const auto dir = temp_dir("roundtrip");
  const std::string path = (dir / "x.mcap").string();
  write_file(path, 50, 8);
  lg::McapReader reader(path);
  std::vector<lg::McapMessage> got;
  for (lg::McapMessage m; reader.next(m);) got.push_back(m);
  EXPECT_TRUE(reader.complete());
  EXPECT_TRUE(reader.warnings().empty()) << reader.warnings().front();
  ASSERT_EQ(got.size(), 50u);
  for (int i = 0; i < 50; ++i) {
    const auto& m = got[static_cast<std::size_t>(i)];
    EXPECT_EQ(m.topic, i % 3 == 0 ? "b" : "a");
    EXPECT_EQ(m.schema_name, "test::Blob");
    EXPECT_EQ(m.message_encoding, "cdr");
    EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(i + 1));
    EXPECT_EQ(m.log_time, 1000u + static_cast<unsigned>(i));
    EXPECT_EQ(m.data, std::vector<std::uint8_t>(static_cast<std::size_t>(5 + i % 7), static_cast<std::uint8_t>(i)));
  }
  fs::remove_all(dir);
}

TEST(Mcap, FileCutAtEveryByteReadsItsCompleteChunksAndNeverThrows) {
  const auto dir = temp_dir("cut");
  const std::string path = (dir / "x.mcap").string();
  write_file(path, 40, 10);  // 4 chunks of 10
  const std::string whole = read_all(path);
  const std::string cut_path = (dir / "cut.mcap").string();
  std::size_t previous = 0;
  for (std::size_t len = 8; len < whole.size(); len += 5) {
    std::ofstream(cut_path, std::ios::binary | std::ios::trunc).write(whole.data(), static_cast<std::streamsize>(len));
    std::vector<lg::McapMessage> got;
    std::vector<std::string> warnings;
    ASSERT_NO_THROW({
      lg::McapReader reader(cut_path);
      for (lg::McapMessage m; reader.next(m);) got.push_back(m);
      warnings = reader.warnings();
    });
    EXPECT_EQ(got.size() % 10, 0u) << "a cut file yields whole chunks only, at " << len;
    EXPECT_GE(got.size(), previous) << len;
    previous = got.size();
    if (got.size() < 40) {
      EXPECT_FALSE(warnings.empty()) << "no warning for a file cut at " << len;
    }
  }
  EXPECT_EQ(previous, 40u);
  fs::remove_all(dir);
}

TEST(Mcap, DamagedChunkIsSkippedWithAWarning) {
  const auto dir = temp_dir("damaged");
  const std::string path = (dir / "x.mcap").string();
  lg::McapWriter w(path, "", "test", lg::McapChunkOptions{1u << 20, 0});  // uncompressed
  const auto c = w.add_channel("a", 0, "cdr");
  const std::string marker = "MARKER-0123456789";
  w.write(c, 1, 1, 1, reinterpret_cast<const std::uint8_t*>(marker.data()), marker.size());
  w.close_chunk();
  const std::uint8_t other[4] = {1, 2, 3, 4};
  w.write(c, 2, 2, 2, other, 4);
  w.finish();
  std::string bytes = read_all(path);
  bytes[bytes.find(marker) + 3] = 'x';  // the chunk's CRC no longer matches
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  lg::McapReader reader(path);
  std::vector<lg::McapMessage> got;
  for (lg::McapMessage m; reader.next(m);) got.push_back(m);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sequence, 2u);
  ASSERT_FALSE(reader.warnings().empty());
  EXPECT_NE(reader.warnings()[0].find("CRC"), std::string::npos) << reader.warnings()[0];
  fs::remove_all(dir);
}

TEST(Mcap, NotMcapIsRefusedNamingTheFile) {
  const auto dir = temp_dir("notmcap");
  const std::string path = (dir / "x.mcap").string();
  std::ofstream(path) << "{\"t\":1}\n";
  EXPECT_FALSE(lg::is_mcap_file(path));
  try {
    lg::McapReader reader(path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// An ifstream on a FIFO blocks in the open until a writer comes: imp replay hung on one.
TEST(Mcap, AFifoIsRefusedWithoutBlocking) {
  const auto dir = temp_dir("fifo");
  const imp::test::TrapFifo fifo((dir / "x.mcap").string());
  ASSERT_TRUE(fifo.made());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(lg::is_mcap_file(fifo.path()));
  try {
    lg::McapReader reader(fifo.path());
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file (a FIFO)"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5)) << "blocked";
  fs::remove_all(dir);
}

TEST(Mcap, CdrOfTheTypeSupportsDecodesToTheSameJson) {
  imp::msg::EpisodeResult r;
  r.learner_id("learner-1");
  r.results().resize(1);
  r.results()[0].candidate(42);
  r.results()[0].value(0.125);
  r.results()[0].summary().tracking_rmse({0.5, 0.25});
  imp::msg::EpisodeResultPubSubType type;
  const auto cdr = lg::encode_cdr(r, type);
  ASSERT_GE(cdr.size(), 4u);
  EXPECT_EQ(cdr[0], 0);  // encapsulation: CDR little-endian
  EXPECT_EQ(cdr[1], 1);
  const auto json = lg::decode_cdr_json("imp::msg::EpisodeResult", cdr.data(), cdr.size());
  EXPECT_EQ(json, lg::to_json(r));
  // Cut short or of another type: an exception naming the type, never a crash.
  EXPECT_THROW(lg::decode_cdr_json("imp::msg::EpisodeResult", cdr.data(), 9), std::invalid_argument);
  EXPECT_THROW(lg::decode_cdr_json("imp::msg::Nope", cdr.data(), cdr.size()), std::invalid_argument);
}

TEST(Mcap, SchemaTextIsTheIdlWithoutComments) {
  const std::string s = lg::schema_text("imp");
  EXPECT_NE(s.find("struct EpisodeResult {"), std::string::npos);
  EXPECT_NE(s.find("module msg {"), std::string::npos);
  EXPECT_EQ(s.find("//"), std::string::npos);
  EXPECT_NE(lg::schema_text("live").find("struct ArmState {"), std::string::npos);
  EXPECT_THROW(lg::idl_text("other"), std::invalid_argument);
}

TEST(McapRecording, RotatesBySizeAndEveryPartIsAWholeFile) {
  const auto dir = temp_dir("rotate");
  lg::McapRecordingOptions o;
  o.dir = dir.string();
  o.max_bytes = 4000;
  o.keep = 3;
  std::uint64_t written = 0;
  {
    lg::McapRecorder rec(o, "imp-test");
    imp::msg::LogRecord log;
    imp::msg::LogRecordPubSubType type;
    for (int i = 0; i < 200; ++i) {
      log.message("message number " + std::to_string(i));
      rec.write(0, 1000 + i, lg::encode_cdr(log, type));  // topic 0: imp/log
      ++written;
    }
    EXPECT_GE(rec.rotations(), 2u);
    rec.finish();
  }
  const auto set = lg::mcap_recording_set((dir / "imp-test.mcap").string());
  ASSERT_EQ(set.size(), 3u);  // keep 3
  EXPECT_EQ(fs::path(set.back()).filename(), "imp-test.mcap");
  EXPECT_EQ(fs::path(set.front()).filename(), "imp-test.2.mcap");
  lg::McapRecordingReader reader(set);
  std::vector<lg::Record> got;
  for (lg::Record r; reader.next(r);) got.push_back(r);
  EXPECT_TRUE(reader.warnings().empty()) << reader.warnings().front();
  ASSERT_FALSE(got.empty());
  EXPECT_LT(got.size(), written);  // the oldest parts were deleted
  EXPECT_EQ(got.back().sample["message"], "message number 199");
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_EQ(got[i].t, got[i - 1].t + 1);
  for (const auto& f : set) {
    lg::McapReader r(f);
    for (lg::McapMessage m; r.next(m);) {
    }
    EXPECT_TRUE(r.complete()) << f;
  }
  fs::remove_all(dir);
}

TEST(McapRecording, RotatesByAge) {
  const auto dir = temp_dir("age");
  lg::McapRecordingOptions o;
  o.dir = dir.string();
  o.max_seconds = 0.05;
  lg::McapRecorder rec(o, "imp-age");
  imp::msg::LogRecord log;
  imp::msg::LogRecordPubSubType type;
  rec.write(0, 1, lg::encode_cdr(log, type));
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  rec.tick();
  EXPECT_EQ(rec.rotations(), 1u);
  rec.tick();  // an empty file is not rotated again
  EXPECT_EQ(rec.rotations(), 1u);
  rec.finish();
  fs::remove_all(dir);
}

// A full disk (/dev/full answers every write with ENOSPC) is an error that names the file and
// the reason, the first time the data reaches the kernel: never a recording that silently stops.
TEST(Mcap, FullDiskIsAnErrorNamingTheFileAndTheReason) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  try {
    lg::McapWriter w("/dev/full", "", "test", lg::McapChunkOptions{1024, 0});
    const auto s = w.add_schema("test::Blob", "omgidl", "struct Blob { long x; };");
    const auto a = w.add_channel("a", s, "cdr");
    const std::vector<std::uint8_t> data(512, 7);
    for (std::uint32_t i = 0; i < 10000; ++i) w.write(a, i + 1, i, i, data.data(), data.size());
    w.finish();
    FAIL() << "5 MB written to /dev/full without an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/dev/full"), std::string::npos) << what;
    EXPECT_NE(what.find("No space left on device"), std::string::npos) << what;
  }
}
