// A secured Fast DDS participant (Debian's libfastrtps 2.9: PKI-DH, Access-Permissions,
// AES-GCM-GMAC) for the interop tests of DDS Security (tests/tests/security_fastdds.rs).
// The samples are handled as their CDR bytes (a raw type support with the ROS 2 type
// name), so no generated code stands between the wire and the test.
//
//   fastdds_peer listen DOMAIN ENCLAVE_DIR SECONDS [UNTIL_S]
//       reads rt/cop (balance_msgs/CenterOfPressure) for SECONDS, or until a sample
//       stamped UNTIL_S or later has come; writes the line "matched" to stderr once its
//       reader has matched a writer (so a test starts the run then, not after a guessed
//       sleep); prints {"count": N, "last_sec": S, "last_nanosec": NS}
//   fastdds_peer clock DOMAIN ENCLAVE_DIR SECONDS START_S
//       publishes rt/clock (rosgraph_msgs/Clock) at 100 Hz of wall time for SECONDS,
//       starting at START_S and advancing 10 ms a sample; prints {"last_s": S}

#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/rtps/common/SerializedPayload.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

// A sample as its serialized bytes, the 4-byte encapsulation header included.
struct Raw {
  std::vector<unsigned char> bytes;
};

class RawType : public TopicDataType {
 public:
  explicit RawType(const char* name) {
    setName(name);
    m_typeSize = 64 * 1024;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    auto* raw = static_cast<Raw*>(data);
    if (raw->bytes.size() < 4 || raw->bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, raw->bytes.data(), raw->bytes.size());
    payload->length = static_cast<uint32_t>(raw->bytes.size());
    payload->encapsulation = raw->bytes[1] == 1 ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto* raw = static_cast<Raw*>(data);
    raw->bytes.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data]() { return static_cast<uint32_t>(static_cast<Raw*>(data)->bytes.size()); };
  }
  void* createData() override { return new Raw(); }
  void deleteData(void* data) override { delete static_cast<Raw*>(data); }
  bool getKey(void*, InstanceHandle_t*, bool) override { return false; }
};

// The DDS Security built-in plugins with the enclave's files (as rmw_fastrtps sets them).
DomainParticipantQos secured_qos(const std::string& dir) {
  DomainParticipantQos q;
  auto& p = q.properties().properties();
  auto file = [&](const char* f) { return "file://" + dir + "/" + f; };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file("identity_ca.cert.pem"));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file("cert.pem"));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file("key.pem"));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                 file("permissions_ca.cert.pem"));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions",
                 file("permissions.p7s"));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  q.name("fastdds_peer");
  return q;
}

uint32_t u32_le(const std::vector<unsigned char>& b, size_t at) {
  uint32_t v = 0;
  if (at + 4 <= b.size()) std::memcpy(&v, b.data() + at, 4);
  return v;
}

// The topic `name` of the raw type `type_name`, registered on `dp` (which keeps it).
Topic* raw_topic(DomainParticipant* dp, const char* type_name, const char* name) {
  TypeSupport type(new RawType(type_name));
  type.register_type(dp);
  return dp->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
}

int listen(DomainParticipant* dp, double seconds, double until_s) {
  Topic* topic = raw_topic(dp, "balance_msgs::msg::dds_::CenterOfPressure_", "rt/cop");
  Subscriber* sub = dp->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  DataReaderQos rq = DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  rq.history().kind = KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 1000;
  DataReader* reader = topic && sub ? sub->create_datareader(topic, rq) : nullptr;
  if (reader == nullptr) {
    std::fprintf(stderr, "fastdds_peer: cannot create the reader of rt/cop\n");
    return 1;
  }
  uint64_t count = 0;
  uint32_t sec = 0, nanosec = 0;
  bool matched = false, done = false;
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  Raw raw;
  SampleInfo info;
  while (!done && std::chrono::steady_clock::now() < end) {
    if (!matched) {
      SubscriptionMatchedStatus st;
      if (reader->get_subscription_matched_status(st) == ReturnCode_t::RETCODE_OK &&
          st.current_count > 0) {
        matched = true;
        std::fprintf(stderr, "matched\n");
        std::fflush(stderr);
      }
    }
    while (reader->take_next_sample(&raw, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      // std_msgs/Header first: builtin_interfaces/Time (int32 sec, uint32 nanosec) after
      // the encapsulation header (little-endian: the suite writes CDR_LE).
      ++count;
      sec = u32_le(raw.bytes, 4);
      nanosec = u32_le(raw.bytes, 8);
      if (until_s > 0.0 && sec + nanosec * 1e-9 >= until_s - 1e-9) done = true;
    }
    if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::printf("{\"count\": %llu, \"last_sec\": %u, \"last_nanosec\": %u}\n",
              static_cast<unsigned long long>(count), sec, nanosec);
  return 0;
}

int clock(DomainParticipant* dp, double seconds, double start_s) {
  Topic* topic = raw_topic(dp, "rosgraph_msgs::msg::dds_::Clock_", "rt/clock");
  Publisher* pub = dp->create_publisher(PUBLISHER_QOS_DEFAULT);
  DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  wq.history().kind = KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  DataWriter* writer = topic && pub ? pub->create_datawriter(topic, wq) : nullptr;
  if (writer == nullptr) {
    std::fprintf(stderr, "fastdds_peer: cannot create the writer of rt/clock\n");
    return 1;
  }
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  double t = start_s;
  Raw raw;
  while (std::chrono::steady_clock::now() < end) {
    int32_t sec = static_cast<int32_t>(t);
    uint32_t nanosec = static_cast<uint32_t>((t - sec) * 1e9 + 0.5);
    raw.bytes = {0, 1, 0, 0};
    raw.bytes.resize(12);
    std::memcpy(raw.bytes.data() + 4, &sec, 4);
    std::memcpy(raw.bytes.data() + 8, &nanosec, 4);
    writer->write(&raw);
    t += 0.01;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("{\"last_s\": %.3f}\n", t - 0.01);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: fastdds_peer listen DOMAIN ENCLAVE_DIR SECONDS [UNTIL_S]\n"
                 "       fastdds_peer clock DOMAIN ENCLAVE_DIR SECONDS START_S\n");
    return 2;
  }
  std::string mode = argv[1];
  int domain = std::atoi(argv[2]);
  std::string dir = argv[3];
  double seconds = std::atof(argv[4]);
  // Fast DDS logs to stdout by default, and it logged errors there while the participant
  // was deleted after the result (an ACKNACK for a reader already gone), which broke the
  // test's parse: stdout carries the result alone, every log line goes to stderr.
  {
    auto to_stderr = std::make_unique<eprosima::fastdds::dds::StdoutErrConsumer>();
    to_stderr->stderr_threshold(eprosima::fastdds::dds::Log::Kind::Info);
    eprosima::fastdds::dds::Log::ClearConsumers();
    eprosima::fastdds::dds::Log::RegisterConsumer(std::move(to_stderr));
  }
  DomainParticipant* dp =
      DomainParticipantFactory::get_instance()->create_participant(domain, secured_qos(dir));
  if (dp == nullptr) {
    std::fprintf(stderr, "fastdds_peer: the secured participant was refused (enclave %s)\n",
                 dir.c_str());
    return 1;
  }
  int rc = 2;
  if (mode == "listen") {
    rc = listen(dp, seconds, argc >= 6 ? std::atof(argv[5]) : 0.0);
  } else if (mode == "clock" && argc >= 6) {
    rc = clock(dp, seconds, std::atof(argv[5]));
  }
  dp->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(dp);
  return rc;
}
