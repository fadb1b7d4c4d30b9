#include "pomnet/dds/participant.hpp"

#include <cstdlib>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <set>
#include <spdlog/spdlog.h>
#include <tinyxml2.h>

namespace pomnet::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

// The profile_name of the participant marked is_default_profile="true" in an
// XML profile file; empty when none. Fast DDS 2.9's load_XML_profiles_file()
// does not make that profile the default QoS (only the environment's file
// gets that treatment), so we look it up and ask for it by name.
std::string default_participant_profile(const std::string& file) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) return {};
  std::string found;
  auto visit = [&](auto&& self, const tinyxml2::XMLElement* e) -> void {
    for (; e != nullptr && found.empty(); e = e->NextSiblingElement()) {
      if (std::string_view(e->Name()) == "participant" && e->Attribute("is_default_profile", "true") &&
          e->Attribute("profile_name") != nullptr) {
        found = e->Attribute("profile_name");
        return;
      }
      self(self, e->FirstChildElement());
    }
  };
  visit(visit, doc.FirstChildElement());
  return found;
}

// Loads each file once per process (Fast DDS complains about profiles
// defined twice).
bool load_profile_file_once(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  if (loaded.count(file) != 0) return true;
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) !=
      ReturnCode_t::RETCODE_OK) {
    return false;
  }
  loaded.insert(file);
  return true;
}

}  // namespace

Participant::Participant(const ParticipantOptions& options, ParticipantRole role) : domain_id_(options.domain_id) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Reads $FASTRTPS_DEFAULT_PROFILES_FILE (or ./DEFAULT_FASTRTPS_PROFILES.xml)
  // and makes its default profile the default QoS. Must come first.
  factory->load_profiles();
  std::string profile = options.profile_name;
  if (!options.profile_file.empty()) {
    if (!load_profile_file_once(options.profile_file)) {
      throw std::runtime_error("DDS profile '" + options.profile_file +
                               "' could not be loaded (missing file or invalid XML)");
    }
    if (profile.empty()) profile = default_participant_profile(options.profile_file);
  }
  fdds::DomainParticipantQos qos;
  if (!profile.empty()) {
    if (factory->get_participant_qos_from_profile(profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS participant profile '" + profile + "' not found" +
                               (options.profile_file.empty() ? std::string()
                                                             : " in '" + options.profile_file + "'"));
    }
  } else {
    factory->get_default_participant_qos(qos);
  }
  // A discovery-server CLIENT learns only the endpoints of the topics it
  // matches; an observer must see every node's, so it joins as SUPER_CLIENT.
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  if (role == ParticipantRole::observer &&
      discovery.discoveryProtocol == eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT)
    discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SUPER_CLIENT;
  if (!options.name.empty()) {
    qos.name(options.name);
  } else if (qos.name().size() == 0 || qos.name().to_string() == "RTPSParticipant") {
    qos.name("pomnet");  // rather than Fast DDS's default name
  }
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain_id), qos);
  if (participant_ == nullptr) {
    throw std::runtime_error("could not create a DDS participant on domain " +
                             std::to_string(options.domain_id) +
                             (options.profile_file.empty() ? std::string()
                                                           : " with profile '" + options.profile_file + "'"));
  }
  spdlog::debug("DDS participant '{}' on domain {}", name(), options.domain_id);
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::string Participant::name() const { return participant_->get_qos().name().to_string(); }

fdds::Topic& Participant::topic(const std::string& topic_name, const std::string& type_name,
                                fdds::TypeSupport (*make_type)()) {
  std::lock_guard lock(mutex_);
  if (auto it = topics_.find(topic_name); it != topics_.end()) return *it->second;
  fdds::TypeSupport type = make_type();
  if (type.register_type(participant_, type_name) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("could not register DDS type " + type_name);
  }
  fdds::Topic* t = participant_->create_topic(topic_name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("could not create DDS topic " + topic_name);
  topics_.emplace(topic_name, t);
  return *t;
}

}  // namespace pomnet::dds
