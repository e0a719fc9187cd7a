#pragma once
// Typed writers and readers with QoS presets per topic kind. A reader's listener only moves
// samples into a queue (it never throws and does no work); the owning thread takes them.

#include "imp/dds/contract_bounds.hpp"
#include "imp/dds/participant.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <atomic>
#include <memory>
#include <functional>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace imp::dds {

enum class TopicKind {
  state,   ///< reliable, transient-local, keep-last 1 per key (status, scenes, trajectories)
  stream,  ///< reliable, volatile; readers keep-all, writers keep-last stream_writer_depth per
           ///< key, so that a reader that stops acknowledging cannot block them (requests, results)
  log,     ///< reliable, transient-local, keep-last 1000 (log records, progress history)
  sample,  ///< best-effort, volatile, keep-last 1 per key (arm state at the control rate)
  command  ///< reliable, volatile, keep-last 1 per key, deadline 100 ms (arm commands, setpoints)
};

/// Samples per instance a TopicKind::stream writer keeps for readers that have not acknowledged
/// them yet (a worker's requests, a learner's results: a learner holds at most 96 in flight per
/// worker; 512 of ~1.2 kB each per instance bound the memory a stuck reader can cost).
inline constexpr int stream_writer_depth = 64;

/// The deadline of TopicKind::command: writers offer it, readers request it (live.idl).
inline constexpr std::chrono::milliseconds command_deadline{100};

eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind kind);
/// writer_qos(kind), but a stream writer keeps every sample until each reader has it (and a
/// write waits up to 5 s for room): for a tool that republishes a recording (imp replay),
/// where a slow reader must throttle the tool, not lose samples to keep-last.
eprosima::fastdds::dds::DataWriterQos lossless_writer_qos(TopicKind kind);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind kind);

/// An endpoint's GUID as 32 hex digits (what the request handshake exchanges).
std::string handle_hex(const eprosima::fastrtps::rtps::InstanceHandle_t& handle);

/// A fastddsgen PubSubType whose key and (de)serialization fail with `false`, never with an
/// exception: the generated getKey serializes the key into a buffer sized for 255 characters
/// and throws for a longer one, in the middleware's receive thread — one sample with an
/// over-long key killed the service that read it — and the generated deserialize catches
/// only one exception type. A false return makes Fast DDS drop the sample. A payload or a
/// sample larger than the contract's bounds (contract_bounds.hpp) is dropped too; every
/// dropped sample, undecodable ones included, is counted.
template <class PubSub>
class GuardedPubSub final : public PubSub {
  using Data = typename PubSub::type;

 public:
  /// Above this many bytes a type's largest sample is not what Fast DDS should preallocate.
  static constexpr std::uint32_t preallocation_limit = 64u * 1024u;
  /// The first size of a payload of such a type (it grows to the sample it holds).
  static constexpr std::uint32_t initial_payload = 4096u;

  // Every type of the contract is bounded (idl/imp.idl), so fastddsgen calls it bounded and
  // sizes it at its largest sample (a Trajectory: 640 MB, an EpisodeRequest: 20 MB); Fast DDS
  // then preallocates every payload of every history at that size, and drops a larger one
  // itself, uncounted. The type says it is unbounded instead: payloads start at the largest
  // size up to 64 KiB (above it at 4 KiB) and grow to the sample they hold, and
  // max_payload_bytes<Data>() refuses, and counts, one over the largest size before it is
  // decoded.
  GuardedPubSub() {
    if (this->m_typeSize > preallocation_limit) {
      this->m_typeSize = initial_payload;
      sized_by_sample_ = true;
    }
  }
  bool is_bounded() const override { return false; }
  /// Whether Fast DDS sizes this type's payloads by the sample (see the constructor).
  bool sized_by_sample() const { return sized_by_sample_; }

  /// Samples of this type dropped in this process: over the contract's bounds, or undecodable.
  static std::uint64_t rejected() { return rejected_count().load(); }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    try {
      return PubSub::serialize(data, payload);
    } catch (...) {
      return false;
    }
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    last_refused_object() = nullptr;
    if (payload->length > max_payload_bytes<Data>()) return reject(data);
    try {
      if (!PubSub::deserialize(payload, data)) return reject(data);  // undecodable: counted too
    } catch (...) {
      return reject(data);
    }
    return within_contract(*static_cast<const Data*>(data)) || reject(data);
  }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override {
    // A sample that arrives without its key (a writer whose type has none, as a rogue's raw
    // one) is decoded twice by Fast DDS 2.9: once into a key object, right before this call on
    // it in the same thread (DataReaderHistory ignores whether that decode succeeded), and
    // again when it is taken. Only the take's refusal counts, so one sample is one rejection.
    if (data != nullptr && last_refused_object() == data) {
      last_refused_object() = nullptr;
      --rejected_count();
    }
    try {
      if (PubSub::getKey(data, handle, force_md5)) return true;
    } catch (...) {
    }
    // A key that cannot be computed (over 255 characters: the generated code throws) gets a
    // sentinel instance instead of a refusal: when a reliable reader's getKey fails, Fast DDS
    // 2.9 later aborts the process on an assertion (DataReaderHistory::update_instance_nts,
    // from a heartbeat; Debian builds keep assertions): one sample with a 300-character key
    // from any participant killed imp-physics, imp-learner, imp-generator, imp-logger and
    // imp ps (tests/integration/scripts/hostile_fields.sh). The sample is still dropped, when
    // it is taken: deserialize refuses it (and counts it, the key breaking the contract's
    // bounds, when the rest decodes).
    for (std::size_t i = 0; i < 16; ++i) handle->value[i] = 0xFF;
    return true;
  }

 private:
  static std::atomic<std::uint64_t>& rejected_count() {
    static std::atomic<std::uint64_t> n{0};
    return n;
  }
  /// The object the last refused decode of this thread wrote into (see getKey).
  static void*& last_refused_object() {
    thread_local void* object = nullptr;
    return object;
  }
  static bool reject(void* data) {
    ++rejected_count();
    last_refused_object() = data;
    return false;
  }
  bool sized_by_sample_ = false;
};

/// `PubSub` is a fastddsgen PubSubType; its data type is `Data`.
template <class PubSub, class Data>
class Writer {
 public:
  Writer(Node& node, const std::string& topic_name, TopicKind kind, bool track_matches = false)
      : Writer(node, topic_name, writer_qos(kind), track_matches) {}
  /// `track_matches`: keep the set of matched readers (matched_participant); the DataWriter is
  /// then deleted with this object, so it must go before its Node, as a Reader does.
  Writer(Node& node, const std::string& topic_name, const eprosima::fastdds::dds::DataWriterQos& qos,
         bool track_matches = false)
      : listener_(this), publisher_(node.publisher()), tracking_(track_matches) {
    auto* topic = node.topic(topic_name, eprosima::fastdds::dds::TypeSupport(new GuardedPubSub<PubSub>()));
    writer_ = tracking_ ? publisher_->create_datawriter(
                              topic, qos, &listener_, eprosima::fastdds::dds::StatusMask::publication_matched())
                        : publisher_->create_datawriter(topic, qos);
    if (!writer_) throw std::runtime_error("cannot create DDS writer on " + topic_name);
  }
  ~Writer() {
    if (!tracking_) return;  // the participant deletes it with its other entities
    writer_->set_listener(nullptr);
    publisher_->delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  /// False when the middleware refused the sample (e.g. resources exhausted).
  bool write(const Data& sample) {
    return writer_->write(const_cast<Data*>(&sample));
  }
  /// Unregisters the instance of `key_sample`'s key: once every reader has acknowledged that,
  /// Fast DDS frees the instance (a writer holds a bounded number; writing registers one).
  /// False when it was not registered.
  bool unregister(const Data& key_sample) {
    return writer_->unregister_instance(const_cast<Data*>(&key_sample),
                                        eprosima::fastrtps::rtps::c_InstanceHandle_Unknown) ==
           ReturnCode_t::RETCODE_OK;
  }
  /// Blocks until every matched reader acknowledged what was written, or `timeout`.
  void wait_acknowledged(std::chrono::milliseconds timeout) {
    const auto ms = timeout.count();
    writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
        static_cast<int32_t>(ms / 1000), static_cast<uint32_t>((ms % 1000) * 1000000)));
  }
  /// Readers currently matched.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  /// This writer's GUID as 32 hex digits: what a reader lists once it has matched it.
  std::string guid_hex() const { return handle_hex(writer_->get_instance_handle()); }
  /// Whether this writer has matched a reader of the participant whose GUID prefix is
  /// `prefix` (24 hex digits). Matching is one-sided: a reader that matched this writer
  /// (what a worker confirms) gets nothing until this writer has matched it too, which under
  /// packet loss can come a discovery round later; a sample written before is never sent to
  /// it (volatile durability).
  bool matched_participant(const std::string& prefix) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = matched_readers_.lower_bound(prefix);
    return it != matched_readers_.end() && it->compare(0, prefix.size(), prefix) == 0;
  }

 private:
  class Listener : public eprosima::fastdds::dds::DataWriterListener {
   public:
    explicit Listener(Writer* owner) : owner_(owner) {}
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
      try {
        const std::string reader = handle_hex(info.last_subscription_handle);
        std::lock_guard<std::mutex> lock(owner_->mutex_);
        if (info.current_count_change > 0) {
          owner_->matched_readers_.insert(reader);
        } else if (info.current_count_change < 0) {
          owner_->matched_readers_.erase(reader);
        }
      } catch (...) {
      }
    }

   private:
    Writer* owner_;
  };

  Listener listener_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  bool tracking_ = false;
  mutable std::mutex mutex_;
  std::set<std::string> matched_readers_;  ///< GUIDs (32 hex digits) of the readers matched now
};

/// A reader's content filter: only samples whose string member `field` equals `value`
/// (Node::filtered_topic).
struct FieldFilter {
  std::string field;
  std::string value;
};

/// A sample with the GUID (32 hex digits) of the writer that sent it; its first 24 digits are
/// the sending participant's GUID prefix (Node::participant_identity).
template <class Data>
struct FromWriter {
  Data sample;
  std::string writer;
};

template <class PubSub, class Data>
class Reader {
 public:
  Reader(Node& node, const std::string& topic_name, TopicKind kind)
      : listener_(this), subscriber_(node.subscriber()) {
    auto* topic = node.topic(topic_name, eprosima::fastdds::dds::TypeSupport(new GuardedPubSub<PubSub>()));
    reader_ = subscriber_->create_datareader(topic, reader_qos(kind), &listener_);
    if (!reader_) throw std::runtime_error("cannot create DDS reader on " + topic_name);
  }
  /// Only the samples that pass `filter`; the others are dropped on arrival, undecoded (a
  /// worker does not decode every other worker's requests, nor a learner every other
  /// learner's results). Where the filter cannot be made (filtered() is false) the reader
  /// takes the whole topic, so the owner still checks what it takes.
  Reader(Node& node, const std::string& topic_name, TopicKind kind, const FieldFilter& filter)
      : listener_(this), subscriber_(node.subscriber()) {
    eprosima::fastdds::dds::TypeSupport type(new GuardedPubSub<PubSub>());
    eprosima::fastdds::dds::TopicDescription* topic =
        node.filtered_topic(topic_name, type, filter.field, filter.value);
    filtered_ = topic != nullptr;
    if (!topic) topic = node.topic(topic_name, type);
    reader_ = subscriber_->create_datareader(topic, reader_qos(kind), &listener_);
    if (!reader_) throw std::runtime_error("cannot create DDS reader on " + topic_name);
  }
  /// Whether the reader was made with its content filter (see the constructor).
  bool filtered() const { return filtered_; }
  /// Deletes the DataReader before the queue its listener fills goes away, so that no
  /// middleware thread can deliver into freed memory.
  ~Reader() {
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// A test run in the middleware's receive thread on every sample before it is queued: false
  /// drops it there (and counts it in gated()), so that the thread waiting in wait_take*() is
  /// not woken for samples it would only discard (a flood). It must be thread-safe and cheap;
  /// the writer is given as its GUID's 32 hex digits. Set it before samples arrive.
  using Gate = std::function<bool(const Data&, const std::string& writer)>;
  void set_gate(Gate gate) {
    std::lock_guard<std::mutex> delivering(delivery_mutex_);
    gate_ = std::move(gate);
  }
  /// Hands every sample that passes the gate to `consumer`, in the middleware's receive thread
  /// (in the writing thread when the writer is in this process: Fast DDS delivers within the
  /// process synchronously), instead of queueing it for wait_take*(): one thread hop less between arrival and the
  /// thread that acts on it (a worker's slot; the request round trip). It must be thread-safe
  /// and must not block for long; exceptions it throws are swallowed (the sample is lost).
  /// Setting another one (or none) returns only once no delivery uses the old one, so that
  /// its owner may then go away.
  using Consumer = std::function<void(Data&& sample, const std::string& writer)>;
  void set_consumer(Consumer consumer) {
    std::lock_guard<std::mutex> delivering(delivery_mutex_);
    consumer_ = std::move(consumer);
  }
  /// Samples the gate dropped so far.
  std::uint64_t gated() const { return gated_.load(); }
  /// Samples lost so far: the middleware saw them sent but could not get them (their writer
  /// had already dropped them), so they never arrive.
  std::uint64_t lost() const { return lost_.load(); }

  /// Every sample received since the last call (possibly none).
  std::vector<Data> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Data> out(std::make_move_iterator(queue_.begin()),
                          std::make_move_iterator(queue_.end()));
    queue_.clear();
    writers_.clear();
    return out;
  }
  /// Waits up to `timeout` for at least one sample, then takes all.
  std::vector<Data> wait_take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    // No wait at all for a zero timeout: a condition wait that has already expired still costs
    // a futex system call (a learner polls its status reader this way on every pump).
    if (timeout.count() > 0) cv_.wait_for(lock, timeout, [&] { return !queue_.empty(); });
    std::vector<Data> out(std::make_move_iterator(queue_.begin()),
                          std::make_move_iterator(queue_.end()));
    queue_.clear();
    writers_.clear();
    return out;
  }
  /// As wait_take, with the writer of each sample (who sent it, for the learner's check that
  /// a result comes from the worker it names).
  std::vector<FromWriter<Data>> wait_take_from(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (timeout.count() > 0) cv_.wait_for(lock, timeout, [&] { return !queue_.empty(); });
    std::vector<FromWriter<Data>> out;
    out.reserve(queue_.size());
    for (std::size_t i = 0; i < queue_.size(); ++i) {
      out.push_back({std::move(queue_[i]), handle_hex(writers_[i])});
    }
    queue_.clear();
    writers_.clear();
    return out;
  }
  /// Writers currently matched.
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }
  /// The GUIDs (32 hex digits) of the writers matched now, sorted.
  std::vector<std::string> matched_writers() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {matched_writers_.begin(), matched_writers_.end()};
  }

 private:
  class Listener : public eprosima::fastdds::dds::DataReaderListener {
   public:
    explicit Listener(Reader* owner) : owner_(owner) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      try {
        Data sample;
        eprosima::fastdds::dds::SampleInfo info;
        while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          // Held while the gate and the consumer run (set_gate/set_consumer wait for it), not
          // around take_next_sample: another receive thread may call this listener holding the
          // middleware's reader lock, which take_next_sample needs.
          std::lock_guard<std::mutex> delivering(owner_->delivery_mutex_);
          if (owner_->gate_ && !owner_->gate_(sample, handle_hex(info.publication_handle))) {
            ++owner_->gated_;
            continue;
          }
          if (owner_->consumer_) {
            try {
              owner_->consumer_(std::move(sample), handle_hex(info.publication_handle));
            } catch (...) {
            }
            sample = Data();
            continue;
          }
          {
            std::lock_guard<std::mutex> lock(owner_->mutex_);
            owner_->queue_.push_back(std::move(sample));
            owner_->writers_.push_back(info.publication_handle);
          }
          sample = Data();  // moved from: the next take starts from a fresh one
          owner_->cv_.notify_one();
        }
      } catch (...) {
        // Never let an exception into the middleware's thread; the sample is dropped.
      }
    }
    // A reliable reader loses a sample when its writer no longer holds it by the time the
    // reader asks for it again (keep-last writers drop the oldest: writer_qos), e.g. a
    // recorder that fell behind under a flood or missed a datagram.
    void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                        const eprosima::fastdds::dds::SampleLostStatus& status) override {
      if (status.total_count_change > 0) {
        owner_->lost_ += static_cast<std::uint64_t>(status.total_count_change);
      }
    }
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& info) override {
      try {
        const std::string writer = handle_hex(info.last_publication_handle);
        std::lock_guard<std::mutex> lock(owner_->mutex_);
        if (info.current_count_change > 0) {
          owner_->matched_writers_.insert(writer);
        } else if (info.current_count_change < 0) {
          owner_->matched_writers_.erase(writer);
        }
      } catch (...) {
      }
    }

   private:
    Reader* owner_;
  };

  Listener listener_;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  bool filtered_ = false;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Data> queue_;
  std::deque<eprosima::fastrtps::rtps::InstanceHandle_t> writers_;  ///< queue_[i]'s writer
  std::set<std::string> matched_writers_;
  std::mutex delivery_mutex_;  ///< held by the listener while it delivers; guards gate_, consumer_
  Gate gate_;
  Consumer consumer_;
  std::atomic<std::uint64_t> gated_{0};
  std::atomic<std::uint64_t> lost_{0};
};

}  // namespace imp::dds
