// Recording formats side by side: the samples of a real recording (an MCAP file of
// imp-logger) written again as MCAP (CDR, zstd chunks) and as the older JSON lines, by the
// logger's own writers, in one process. Prints bytes per episode (per EpisodeResult) and the
// writer's CPU per message for both, and their ratios. What it measures is the logger's work
// after a sample is taken from DDS (encode, compress, write); the DDS receive path is the same
// for both formats and not included. docs/benchmarks.md.
//   recording_bench FILE.mcap [--repeat N] [--chunk-ms MS]
#include "imp/logger/mcap_recording.hpp"
#include "imp/logger/recording.hpp"
#include "imp/logger/topic_types.hpp"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>

namespace fs = std::filesystem;
namespace lg = imp::logger;

namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct Sample {
  virtual ~Sample() = default;
  virtual void to_jsonl(lg::RecordingWriter& w) = 0;
  virtual void to_mcap(lg::McapRecorder& r) = 0;
  std::int64_t t = 0;
  std::size_t topic_index = 0;
  std::string topic;
};

template <class PubSub, class Data>
struct TypedSample final : Sample {
  Data data;
  PubSub type;
  void to_jsonl(lg::RecordingWriter& w) override { w.write({t, topic, lg::to_json(data)}); }
  void to_mcap(lg::McapRecorder& r) override { r.write(topic_index, t, lg::encode_cdr(data, type)); }
};

std::unique_ptr<Sample> decode(const lg::McapMessage& m) {
  std::unique_ptr<Sample> out;
  std::size_t index = 0;
  lg::for_each_topic([&](const lg::TopicInfo& info, auto tag) {
    using Tag = decltype(tag);
    if (out || m.topic != info.topic) {
      ++index;
      return;
    }
    auto s = std::make_unique<TypedSample<typename Tag::pubsub, typename Tag::data>>();
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.data.size()));
    std::copy(m.data.begin(), m.data.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(m.data.size());
    if (s->type.deserialize(&payload, &s->data)) {
      s->t = static_cast<std::int64_t>(m.log_time);
      s->topic = info.topic;
      s->topic_index = index;
      out = std::move(s);
    }
    ++index;
  });
  return out;
}

std::uint64_t dir_bytes(const fs::path& d) {
  std::uint64_t n = 0;
  for (const auto& e : fs::directory_iterator(d)) n += fs::file_size(e.path());
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"recording_bench: MCAP vs JSON lines on the samples of a real recording"};
  std::string file;
  int repeat = 3;
  double chunk_ms = 500;
  app.add_option("FILE", file, "An MCAP recording of imp-logger")->required()->check(CLI::ExistingFile);
  app.add_option("--repeat", repeat, "Passes per format (the fastest is reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--chunk-ms", chunk_ms, "MCAP chunk length in recorded time, as the logger's --chunk-ms")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e6));
  CLI11_PARSE(app, argc, argv);

  std::vector<std::unique_ptr<Sample>> samples;
  std::size_t episodes = 0, skipped = 0;
  {
    lg::McapReader reader(file);
    for (lg::McapMessage m; reader.next(m);) {
      auto s = decode(m);
      if (!s) {
        ++skipped;
        continue;
      }
      if (s->topic == imp::dds::topic::episode_result) ++episodes;
      samples.push_back(std::move(s));
    }
  }
  if (samples.empty() || episodes == 0) {
    std::cerr << "recording_bench: " << file << " holds no episode results (" << samples.size()
              << " samples)\n";
    return 1;
  }
  const fs::path base = fs::temp_directory_path() / ("imp-recording-bench-" + std::to_string(::getpid()));
  double best_json = 1e300, best_mcap = 1e300;
  std::uint64_t json_bytes = 0, mcap_bytes = 0;
  const auto chunk_ns = static_cast<std::int64_t>(chunk_ms * 1e6);
  for (int pass = 0; pass < repeat; ++pass) {
    fs::remove_all(base);
    fs::create_directories(base / "jsonl");
    fs::create_directories(base / "mcap");
    {
      lg::RecordingWriter w(lg::RecordingOptions{(base / "jsonl").string(), 1ull << 40, 1}, "bench");
      const double c0 = cpu_seconds();
      for (auto& s : samples) s->to_jsonl(w);
      w.flush();
      best_json = std::min(best_json, cpu_seconds() - c0);
    }
    json_bytes = dir_bytes(base / "jsonl");
    {
      lg::McapRecordingOptions o;
      o.dir = (base / "mcap").string();
      o.max_bytes = 0;
      lg::McapRecorder r(o, "bench");
      const double c0 = cpu_seconds();
      std::int64_t chunk_start = samples.front()->t;
      for (auto& s : samples) {
        if (s->t - chunk_start >= chunk_ns) {  // the logger's --chunk-ms, in recorded time
          r.flush();
          chunk_start = s->t;
        }
        s->to_mcap(r);
      }
      r.finish();
      best_mcap = std::min(best_mcap, cpu_seconds() - c0);
    }
    mcap_bytes = dir_bytes(base / "mcap");
  }
  fs::remove_all(base);

  const double n = static_cast<double>(samples.size());
  const double e = static_cast<double>(episodes);
  std::printf("recording_bench: %s: %zu messages, %zu episode results (%zu not decodable, skipped)\n",
              file.c_str(), samples.size(), episodes, skipped);
  std::printf("%-28s %14s %14s %10s\n", "", "JSON lines", "MCAP+zstd", "JSON/MCAP");
  std::printf("%-28s %14llu %14llu %10.2f\n", "bytes", static_cast<unsigned long long>(json_bytes),
              static_cast<unsigned long long>(mcap_bytes),
              static_cast<double>(json_bytes) / static_cast<double>(mcap_bytes));
  std::printf("%-28s %14.0f %14.0f %10.2f\n", "bytes per episode", static_cast<double>(json_bytes) / e,
              static_cast<double>(mcap_bytes) / e,
              static_cast<double>(json_bytes) / static_cast<double>(mcap_bytes));
  std::printf("%-28s %14.2f %14.2f %10.2f\n", "writer CPU per message (us)", best_json / n * 1e6,
              best_mcap / n * 1e6, best_json / best_mcap);
  std::printf("(CPU: fastest of %d passes, CLOCK_PROCESS_CPUTIME_ID; MCAP chunks every %.0f ms of recorded time)\n",
              repeat, chunk_ms);
  return 0;
}
