// A plugin that brings its own topic type (Probe.idl, library singularis_test_probe_msgs) exactly
// as an out-of-tree plugin would: the type's TopicTraits from makeTopicType with the library's
// embedded IDL files, registered in the registration function. Two components:
//   probe_source  periodic: writes the ProbeSample of each cycle k (the formulas of Probe.idl),
//                 finishes after `count` samples;
//   probe_check   data-triggered: checks every sample it reads against those formulas (of the
//                 sample's own cycle), fails at the first mismatch, finishes after `expect`
//                 correct samples.
#include "singularis/framework/registry.hpp"
#include "singularis/framework/topic_type_support.hpp"
#include "singularis_test/ProbePubSubTypes.h"
#include "singularis_test_probe_msgs_idl_files.hpp"

#include <cmath>
#include <cstring>

namespace singularis::framework {
SINGULARIS_DECLARE_TOPIC_TYPE(singularis_test::ProbeSample)

const TopicType& TopicTraits<singularis_test::ProbeSample>::type() {
  static const TopicType t =
      makeTopicType<singularis_test::ProbeSample, singularis_test::ProbeSamplePubSubType>("ProbeSample",
                                                                                       singularis_test::idlFiles());
  return t;
}
}  // namespace singularis::framework

namespace probe {

using namespace singularis::framework;
using singularis_test::ProbeSample;

void expected(std::uint64_t k, ProbeSample& s) {
  const double x = static_cast<double>(k);
  s.value(0.5 * x + 0.125);
  s.counter(static_cast<long long>(3 * k + 1));
  s.vec()[0] = x;
  s.vec()[1] = -x;
  s.vec()[2] = x * x / 4.0;
  s.label("probe");
  s.odd(k % 2 == 1);
}

class Source final : public Component {
 public:
  Source() {
    declareOutput(out_, "out", "the probe sample of each cycle");
    declareParameter(count_, "count", 100, "finish after this many samples", Range<int>::atLeast(1));
  }
  UpdateCode update(const CycleInfo& cycle) noexcept override {
    expected(cycle.cycle, out_.sample());
    if (!out_.write()) return UpdateCode::kError;
    return ++written_ >= *count_ ? UpdateCode::kFinished : UpdateCode::kOk;
  }

 private:
  Output<ProbeSample> out_;
  Parameter<int> count_;
  int written_ = 0;
};

class Check final : public Component {
 public:
  Check() {
    declareInput(in_, "in", "probe samples to check");
    declareParameter(expect_, "expect", 100, "finish after this many correct samples", Range<int>::atLeast(1));
  }
  UpdateCode update(const CycleInfo&) noexcept override {
    const ProbeSample& s = in_.get();
    expected(in_.cycle(), want_);
    const bool same = s.value() == want_.value() && s.counter() == want_.counter() && s.vec() == want_.vec() &&
                      s.label() == want_.label() && s.odd() == want_.odd();
    if (!same) return UpdateCode::kError;
    return ++correct_ >= *expect_ ? UpdateCode::kFinished : UpdateCode::kOk;
  }

 private:
  Input<ProbeSample> in_;
  Parameter<int> expect_;
  ProbeSample want_;
  int correct_ = 0;
};

}  // namespace probe

SINGULARIS_PLUGIN(registry) {
  registry.addTopicType(singularis::framework::TopicTraits<singularis_test::ProbeSample>::type());
  registry.add<probe::Source>("probe_source", "writes the probe sample of each cycle");
  registry.add<probe::Check>("probe_check", "checks probe samples against their formulas");
}
