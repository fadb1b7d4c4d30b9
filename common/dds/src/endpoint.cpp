#include "pomnet/dds/endpoint.hpp"

#include <stdexcept>

#include <spdlog/spdlog.h>

namespace pomnet::dds {

namespace fdds = eprosima::fastdds::dds;

void MatchState::set(int current) {
  {
    std::lock_guard lock(mutex_);
    count_.store(current);
  }
  cv_.notify_all();
}

void MatchState::notify() {
  { std::lock_guard lock(mutex_); }
  cv_.notify_all();
}

bool MatchState::wait_for(int n, std::chrono::milliseconds timeout) {
  return wait_until([&] { return count_.load() >= n; }, timeout);
}

namespace {

template <typename Qos>
void set_partitions(Qos& qos, const std::vector<std::string>& partitions) {
  for (const auto& p : partitions) qos.partition().push_back(p.c_str());
}

}  // namespace

WriterBase::WriterBase(Participant& participant, fdds::Topic& topic, const WriterOptions& options,
                       const fdds::DataWriterQos& qos)
    : participant_(participant) {
  fdds::PublisherQos pqos = fdds::PUBLISHER_QOS_DEFAULT;
  set_partitions(pqos, options.partitions);
  publisher_ = participant_.get().create_publisher(pqos);
  if (publisher_ == nullptr) throw std::runtime_error("could not create a DDS publisher");
  writer_ = publisher_->create_datawriter(&topic, qos, this, fdds::StatusMask::publication_matched());
  if (writer_ == nullptr) {
    participant_.get().delete_publisher(publisher_);
    throw std::runtime_error("could not create a DDS writer on " + topic.get_name());
  }
}

WriterBase::~WriterBase() {
  writer_->set_listener(nullptr);
  publisher_->delete_datawriter(writer_);
  participant_.get().delete_publisher(publisher_);
}

bool WriterBase::write_raw(void* sample, std::uint32_t size) {
  if (!writer_->write(sample)) {
    failed_.fetch_add(1);
    return false;
  }
  written_.fetch_add(1);
  bytes_.fetch_add(size);
  return true;
}

void WriterBase::on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& info) {
  match_.set(info.current_count);
}

ReaderBase::ReaderBase(Participant& participant, fdds::Topic& topic, const ReaderOptions& options,
                       const fdds::DataReaderQos& qos)
    : participant_(participant) {
  fdds::SubscriberQos sqos = fdds::SUBSCRIBER_QOS_DEFAULT;
  set_partitions(sqos, options.partitions);
  subscriber_ = participant_.get().create_subscriber(sqos);
  if (subscriber_ == nullptr) throw std::runtime_error("could not create a DDS subscriber");
  // Matches are counted from the start (a writer this participant knows
  // already is matched inside create_datareader); samples are taken once the
  // derived class's callback exists (attach).
  reader_ = subscriber_->create_datareader(&topic, qos, this, fdds::StatusMask::subscription_matched());
  if (reader_ == nullptr) {
    participant_.get().delete_subscriber(subscriber_);
    throw std::runtime_error("could not create a DDS reader on " + topic.get_name());
  }
}

ReaderBase::~ReaderBase() {
  subscriber_->delete_datareader(reader_);
  participant_.get().delete_subscriber(subscriber_);
}

void ReaderBase::attach() {
  fdds::StatusMask mask = fdds::StatusMask::data_available();
  mask << fdds::StatusMask::subscription_matched() << fdds::StatusMask::sample_lost();
  reader_->set_listener(this, mask);
  // Samples that arrived before.
  on_data_available(reader_);
}

void ReaderBase::detach() {
  // set_listener waits for a running callback to finish in Fast DDS 2.9.
  reader_->set_listener(nullptr);
}

bool ReaderBase::wait_for_received(std::uint64_t n, std::chrono::milliseconds timeout) {
  return match_.wait_until([&] { return received_.load() >= n; }, timeout);
}

void ReaderBase::deliver(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    callback_errors_.fetch_add(1);
    spdlog::error("reader callback on {} threw: {}", reader_->get_topicdescription()->get_name(), e.what());
  } catch (...) {
    callback_errors_.fetch_add(1);
    spdlog::error("reader callback on {} threw a non-std exception",
                  reader_->get_topicdescription()->get_name());
  }
  received_.fetch_add(1);
  match_.notify();
}

void ReaderBase::on_data_available(fdds::DataReader* reader) {
  try {
    std::lock_guard lock(take_mutex_);
    take_all(*reader);
  } catch (...) {
    // take_all only throws if DDS or the allocator does; never let it out.
    callback_errors_.fetch_add(1);
  }
}

void ReaderBase::on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& info) {
  match_.set(info.current_count);
}

void ReaderBase::on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& status) {
  lost_.fetch_add(static_cast<std::uint64_t>(status.total_count_change));
}

}  // namespace pomnet::dds
