#pragma once
// A DomainParticipant made from an XML profile, owning its topics.
//
// Profile choice, first that applies:
//   1. --profile FILE [--profile-name NAME] (participant_options.hpp): that file; NAME's participant
//      profile, or the file's is_default_profile participant when no name;
//   2. the FASTRTPS_DEFAULT_PROFILES_FILE environment variable (Fast DDS's own);
//   3. Fast DDS built-in defaults (UDPv4 + shared memory, multicast discovery).
// DomainParticipantFactory::load_profiles() is called before any default QoS
// is read; without it the environment's profile is silently ignored
// (FASTDDS-NOTES.md).
//
// Lifetime: Writers, Readers and StatusReporters made on a Participant must be
// destroyed before it. The destructor deletes whatever is left and the
// participant itself, which also removes its /dev/shm segments.

#include <map>
#include <mutex>
#include <string>
#include <string_view>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "pomnet/dds/participant_options.hpp"  // ParticipantOptions
#include "pomnet/dds/topics.hpp"

namespace pomnet::dds {

// What a participant is to discovery. An observer (pomnet doctor) lists every
// node's endpoints: under a discovery-server profile, where a plain client
// hears only of the topics it reads or writes, it joins as a super client.
enum class ParticipantRole { member, observer };

class Participant {
 public:
  // Throws std::runtime_error naming the profile/domain when creation fails.
  explicit Participant(const ParticipantOptions& options, ParticipantRole role = ParticipantRole::member);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant& get() { return *participant_; }
  int domain_id() const { return domain_id_; }
  std::string name() const;

  // The topic of T, registering its type on first use. Thread-safe.
  template <typename T>
  eprosima::fastdds::dds::Topic& topic() {
    using Traits = TopicTraits<T>;
    return topic(std::string(Traits::topic), std::string(Traits::type_name),
                 [] { return eprosima::fastdds::dds::TypeSupport(new typename Traits::PubSubType()); });
  }

 private:
  eprosima::fastdds::dds::Topic& topic(const std::string& topic_name, const std::string& type_name,
                                       eprosima::fastdds::dds::TypeSupport (*make_type)());

  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  int domain_id_ = 0;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace pomnet::dds
