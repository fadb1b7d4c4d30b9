#pragma once
// Typed writer and reader over one pomnet topic, small enough for a test to
// run a publisher and a subscriber in one process.
//
//   dds::Writer<pomnet::UwbReading> w(participant, {.partitions = {partition_for_room("lab")}});
//   dds::Reader<pomnet::UwbReading> r(participant, {.partitions = partitions_for_rooms({"*"})},
//       [](const pomnet::UwbReading& s) { ... });   // runs on the DDS listener thread
//
// The reader callback runs on Fast DDS's listener thread. Nothing may escape
// it: an exception is caught, logged and counted (callback_errors()), and the
// reader goes on with the next sample.
//
// "Matched" does not mean the remote side is ready to receive
// (FASTDDS-NOTES.md): the first volatile samples after a match can be lost.
// Code that needs a sample through must wait for the match and then retry.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/qos.hpp"

namespace pomnet::dds {

struct WriterOptions {
  // Publisher partitions; a room-scoped topic uses {partition_for_room(id)}.
  // Empty: the default (unnamed) partition.
  std::vector<std::string> partitions;
  std::optional<eprosima::fastdds::dds::DataWriterQos> qos;  // default: per topic (qos.hpp)
};

struct ReaderOptions {
  // Subscriber partitions, e.g. partitions_for_rooms({"a", "b"}) or {"*"}.
  std::vector<std::string> partitions;
  std::optional<eprosima::fastdds::dds::DataReaderQos> qos;  // default: per topic (qos.hpp)
};

// Waits until a predicate on counters holds; shared by writer and reader.
class MatchState {
 public:
  void set(int current);  // the number matched now
  int count() const { return count_.load(); }
  bool wait_for(int n, std::chrono::milliseconds timeout);
  void notify();
  template <typename Pred>
  bool wait_until(Pred pred, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, pred);
  }

 private:
  std::atomic<int> count_{0};
  std::mutex mutex_;
  std::condition_variable cv_;
};

class WriterBase : private eprosima::fastdds::dds::DataWriterListener {
 public:
  ~WriterBase() override;
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  std::uint64_t written() const { return written_.load(); }
  std::uint64_t failed() const { return failed_.load(); }
  std::uint64_t bytes() const { return bytes_.load(); }  // serialized CDR bytes written
  int matched() const { return match_.count(); }
  // True once at least n readers are matched; false after timeout.
  bool wait_for_matched(int n, std::chrono::milliseconds timeout) { return match_.wait_for(n, timeout); }
  eprosima::fastdds::dds::DataWriter& get() { return *writer_; }

 protected:
  WriterBase(Participant& participant, eprosima::fastdds::dds::Topic& topic,
             const WriterOptions& options, const eprosima::fastdds::dds::DataWriterQos& qos);
  bool write_raw(void* sample, std::uint32_t size);

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter* writer,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& info) override;

  Participant& participant_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<std::uint64_t> written_{0}, failed_{0}, bytes_{0};
  MatchState match_;
};

template <typename T>
class Writer final : public WriterBase {
 public:
  explicit Writer(Participant& participant, const WriterOptions& options = {})
      : WriterBase(participant, participant.topic<T>(), options,
                   options.qos.value_or(default_writer_qos<T>())) {}
  // False (and counted in failed()) when DDS refused the sample.
  bool write(const T& sample) {
    // Fast DDS takes void*; it only serializes the sample.
    void* p = const_cast<T*>(&sample);
    return write_raw(p, static_cast<std::uint32_t>(T::getCdrSerializedSize(sample)) + 4u);
  }
};

class ReaderBase : private eprosima::fastdds::dds::DataReaderListener {
 public:
  ~ReaderBase() override;
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  std::uint64_t received() const { return received_.load(); }
  std::uint64_t callback_errors() const { return callback_errors_.load(); }
  std::uint64_t lost() const { return lost_.load(); }  // samples DDS reported lost
  int matched() const { return match_.count(); }
  bool wait_for_matched(int n, std::chrono::milliseconds timeout) { return match_.wait_for(n, timeout); }
  // True once received() >= n; false after timeout.
  bool wait_for_received(std::uint64_t n, std::chrono::milliseconds timeout);
  eprosima::fastdds::dds::DataReader& get() { return *reader_; }

 protected:
  ReaderBase(Participant& participant, eprosima::fastdds::dds::Topic& topic,
             const ReaderOptions& options, const eprosima::fastdds::dds::DataReaderQos& qos);
  // Called by the derived class's constructor once it can take samples, and
  // by its destructor before it goes.
  void attach();
  void detach();
  // Takes and delivers every available sample; implemented per type.
  virtual void take_all(eprosima::fastdds::dds::DataReader& reader) = 0;
  // Runs fn, counting the sample and catching anything it throws.
  void deliver(const std::function<void()>& fn);

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader* reader,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& info) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader* reader,
                      const eprosima::fastdds::dds::SampleLostStatus& status) override;

  Participant& participant_;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::atomic<std::uint64_t> received_{0}, callback_errors_{0}, lost_{0};
  std::mutex take_mutex_;  // one delivery at a time, in order
  MatchState match_;
};

template <typename T>
class Reader final : public ReaderBase {
 public:
  using Callback = std::function<void(const T&)>;
  Reader(Participant& participant, const ReaderOptions& options, Callback callback)
      : ReaderBase(participant, participant.topic<T>(), options,
                   options.qos.value_or(default_reader_qos<T>())),
        callback_(std::move(callback)) {
    attach();
  }
  ~Reader() override { detach(); }

 private:
  void take_all(eprosima::fastdds::dds::DataReader& reader) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader.take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // instance disposed / unregistered
      deliver([&] {
        if (callback_) callback_(sample);
      });
    }
  }
  Callback callback_;
};

}  // namespace pomnet::dds
