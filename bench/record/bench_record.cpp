// Recorder throughput: how many messages per second (and MB/s) `singularis record`'s recorder
// sustains with zero loss, for a small sample (JointState, 320 B) and a large one (ModelState,
// ~3.2 kB), beside the raw speed of writing the same bytes to the same disk in the same run.
//
// A child process (this program with --publish) writes N samples on one topic as fast as the
// recorder acknowledges them: a reliable KEEP_ALL writer that waits for acknowledgements every
// 512 samples of a 2048-sample history (as the framework's lockstep writers do), so nothing can be lost and the rate is
// the recorder's. The recorder (singularis::record::Recorder, the same class as the verb) runs in
// this process and writes an MCAP file (zstd and uncompressed); at the end the file is read back
// and every message counted. The peer: the same number of bytes written with fwrite in 1 MiB
// blocks to a file in the same directory, fflush and fsync excluded from neither.
//
//   build/bin/bench_record [--messages N] [--dir DIR] [--domain D]
#include "singularis/framework/participant.hpp"
#include "singularis/mcap/reader.hpp"
#include "singularis/msg/JointStatePubSubTypes.h"
#include "singularis/msg/ModelStatePubSubTypes.h"
#include "singularis/robot_msgs/topic_types.hpp"
#include "singularis/record/recorder.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

namespace {
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

template <class T, class PubSub>
int publish(int domain, const std::string& topic_name, long n) {
  singularis::framework::ParticipantOptions po;
  po.quick_discovery = true;  // announcements 20 ms apart: the recorder discovers it at once
  po.context = "bench_record publisher";
  singularis::framework::DdsParticipant dds(domain, po);  // deletes everything it contains
  auto* p = dds.get();
  fdds::TypeSupport ts(new PubSub());
  ts.register_type(p);
  auto* topic = p->create_topic(topic_name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* pub = dds.publisher();
  fdds::DataWriterQos q = pub->get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_samples = 2048;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = 2048;
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 1000000u);
  q.data_sharing().automatic();  // as the framework's writers
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_MEMORY_MODE;
  auto* w = pub->create_datawriter(topic, q);
  // Wait for the recorder.
  for (int i = 0; i < 1000; ++i) {
    fdds::PublicationMatchedStatus st;
    w->get_publication_matched_status(st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  T sample;
  const auto t0 = Clock::now();
  for (long i = 0; i < n; ++i) {
    sample.stamp().cycle(static_cast<std::uint64_t>(i));
    if (i % 512 == 511) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(30, 0));
    if (w->write(&sample, fdds::HANDLE_NIL) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return 3;
  }
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(30, 0));
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("%.9f\n", s);
  std::fflush(stdout);
  return 0;
}

double rawWrite(const std::string& path, std::uint64_t bytes) {
  std::vector<char> block(1 << 20, 'x');
  const auto t0 = Clock::now();
  FILE* f = std::fopen(path.c_str(), "wb");
  std::uint64_t left = bytes;
  while (left > 0) {
    const std::size_t n = left < block.size() ? static_cast<std::size_t>(left) : block.size();
    std::fwrite(block.data(), 1, n, f);
    std::fflush(f);
    left -= n;
  }
  std::fclose(f);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::remove(path.c_str());
  return s;
}

struct Row {
  std::string type, compression;
  long messages = 0;
  std::uint64_t recorded = 0, lost = 0, bytes = 0, file_bytes = 0;
  double seconds = 0.0, raw_seconds = 0.0;
};

Row runOne(const char* self, const std::string& type, long n, const std::string& dir, int domain,
           singularis::mcap::Compression c) {
  Row row;
  row.type = type;
  row.compression = singularis::mcap::compression_name(c);
  row.messages = n;
  const std::string out = dir + "/bench_record.mcap";
  singularis::record::RecorderOptions o;
  o.domain = domain;
  o.output = out;
  o.compression = c;
  for (const singularis::framework::TopicType* t : singularis::robot_msgs::topicTypes()) o.types.push_back(*t);
  singularis::record::Recorder rec(o);
  rec.start();
  int fds[2];
  if (pipe(fds) != 0) std::exit(1);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    execl(self, self, "--publish", type.c_str(), std::to_string(n).c_str(), std::to_string(domain).c_str(), nullptr);
    _exit(127);
  }
  close(fds[1]);
  char buf[64] = {0};
  const ssize_t got = read(fds[0], buf, sizeof buf - 1);
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  row.seconds = got > 0 ? std::atof(buf) : 0.0;
  rec.stop();
  for (const auto& t : rec.counts()) {
    row.recorded += t.messages;
    row.lost += t.lost;
    row.bytes += t.bytes;
  }
  // Read the file back: every message must be there.
  singularis::mcap::Reader r(out);
  row.recorded = r.statistics().message_count;
  row.file_bytes = r.size();
  std::remove(out.c_str());
  row.raw_seconds = rawWrite(dir + "/bench_record.raw", row.bytes + 31ull * static_cast<std::uint64_t>(n));
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--publish") {
    const std::string type = argv[2];
    const long n = std::atol(argv[3]);
    const int domain = std::atoi(argv[4]);
    if (type == "JointState")
      return publish<singularis::msg::JointState, singularis::msg::JointStatePubSubType>(domain, "bench_state", n);
    return publish<singularis::msg::ModelState, singularis::msg::ModelStatePubSubType>(domain, "bench_model", n);
  }
  long n = 200000;
  std::string dir = "/tmp";
  int domain = 90;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--messages") n = std::atol(argv[i + 1]);
    else if (a == "--dir") dir = argv[i + 1];
    else if (a == "--domain") domain = std::atoi(argv[i + 1]);
    else {
      std::cerr << "usage: bench_record [--messages N] [--dir DIR] [--domain D]\n";
      return 2;
    }
  }
  std::vector<Row> rows;
  for (const std::string type : {"JointState", "ModelState"})
    for (auto c : {singularis::mcap::Compression::None, singularis::mcap::Compression::Zstd})
      rows.push_back(runOne("/proc/self/exe", type, type == "JointState" ? n : n / 4, dir, domain++, c));
  std::cout << std::left << std::setw(12) << "type" << std::setw(8) << "codec" << std::right << std::setw(10)
            << "messages" << std::setw(10) << "recorded" << std::setw(6) << "lost" << std::setw(12) << "msg/s"
            << std::setw(10) << "MB/s" << std::setw(12) << "raw MB/s" << std::setw(10) << "ratio" << std::setw(12)
            << "file MB" << "\n";
  for (const Row& r : rows) {
    const double mbs = static_cast<double>(r.bytes) / 1e6 / r.seconds;
    const double raw = static_cast<double>(r.bytes + 31ull * static_cast<std::uint64_t>(r.messages)) / 1e6 / r.raw_seconds;
    std::cout << std::left << std::setw(12) << r.type << std::setw(8) << r.compression << std::right << std::setw(10)
              << r.messages << std::setw(10) << r.recorded << std::setw(6) << r.lost << std::setw(12) << std::fixed
              << std::setprecision(0) << static_cast<double>(r.messages) / r.seconds << std::setw(10)
              << std::setprecision(1) << mbs << std::setw(12) << raw << std::setw(10) << std::setprecision(3)
              << mbs / raw << std::setw(12) << std::setprecision(1) << static_cast<double>(r.file_bytes) / 1e6 << "\n";
  }
  std::cout << "(msg/s and MB/s: the recorder's sustained rate with zero loss (reliable, flow-controlled "
               "publisher); raw MB/s: fwrite of the same bytes to the same directory, same run)\n";
  return 0;
}
