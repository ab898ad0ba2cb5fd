#include "operators.hpp"

#include <algorithm>
#include <cstring>

namespace singularis::framework::rt {

std::string printable(const std::string& s, std::size_t max) {
  std::string out;
  for (char c : s) {
    if (out.size() >= max) {
      out += "…";
      break;
    }
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return out;
}

const OperatorSpec* RequestGuard::operatorFor(const std::uint8_t* prefix, const std::string& name, bool named) const {
  for (const OperatorSpec& o : ctx_.d.operators) {
    if (o.has_prefix ? std::memcmp(o.prefix.data(), prefix, o.prefix.size()) == 0 : named && o.participant == name)
      return &o;
  }
  return nullptr;
}

bool RequestGuard::admit(const eprosima::fastdds::dds::InstanceHandle_t& writer, bool load, const std::string& what,
                         std::string& why) {
  const std::uint8_t* prefix = writer.value;
  std::string name;
  const bool named = discovery_.nameOf(prefix, name);
  const bool own = trusted_.trustsGuid(prefix);
  const OperatorSpec* op = own ? nullptr : operatorFor(prefix, name, named);
  if (op != nullptr && (!load || op->load)) return true;
  if (own && !load) return true;
  // Refused.
  const std::string who =
      (named ? "participant '" + printable(name, 80) + "'" : std::string("participant")) + " (guid " +
      guidText(prefix, 12) + ")";
  if (op != nullptr || own)
    why = "loading components is off in deployment '" + ctx_.d.name + "'" +
          (op != nullptr ? " for operator " + op->describe() : std::string()) +
          ": an <operator ... load=\"true\"/> allows it";
  else
    why = "not an operator of deployment '" + ctx_.d.name + "': " + who +
          " is neither one of its processes nor declared by an <operator participant=\"NAME\"/> or "
          "<operator guid_prefix=\"…\"/> element";
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(m_);
    count_.fetch_add(1, std::memory_order_relaxed);
    latest_ = who + ": " + what + " (" + why + ")";
    auto it = std::find_if(refused_.begin(), refused_.end(),
                           [&](const RefusedRequest& r) { return r.who == who && r.what == what; });
    if (it == refused_.end()) {
      if (refused_.size() < kMaxRefusedKinds) {
        refused_.push_back({who, what, why, 0});
        it = refused_.end() - 1;
      } else {
        it = refused_.end() - 1;
        if (it->what.rfind("(and other requests)", 0) != 0) {
          it->who = "(several senders)";
          it->what = "(and other requests)";
          it->why = "";
        }
      }
    }
    ++it->count;
    GuidPrefix p{};
    std::copy(prefix, prefix + p.size(), p.begin());
    if (std::find(warned_.begin(), warned_.end(), p) == warned_.end()) {
      warned_.push_back(p);
      first = true;
    }
  }
  if (first)
    ctx_.log << "singularis: warning: " << ctx_.name() << ": refused a request from " << who << ": " << what << ": "
             << why << " (counted in the report and on the status topic; later refusals of this sender are only "
             << "counted)\n";
  return false;
}

std::vector<RefusedRequest> RequestGuard::refused() const {
  std::lock_guard<std::mutex> lock(m_);
  return refused_;
}

std::string RequestGuard::latest() const {
  std::lock_guard<std::mutex> lock(m_);
  return latest_;
}

}  // namespace singularis::framework::rt
