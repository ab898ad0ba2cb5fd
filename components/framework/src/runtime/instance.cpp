#include "instance.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>

#include <cstdio>
#include <exception>

namespace singularis::framework::rt {

using detail::ComponentAccess;
using detail::PortAccess;

namespace {

const char* returnCodeName(const ReturnCode_t& rc) noexcept {
  switch (rc()) {
    case ReturnCode_t::RETCODE_ERROR: return "RETCODE_ERROR";
    case ReturnCode_t::RETCODE_UNSUPPORTED: return "RETCODE_UNSUPPORTED";
    case ReturnCode_t::RETCODE_BAD_PARAMETER: return "RETCODE_BAD_PARAMETER";
    case ReturnCode_t::RETCODE_PRECONDITION_NOT_MET: return "RETCODE_PRECONDITION_NOT_MET";
    case ReturnCode_t::RETCODE_OUT_OF_RESOURCES: return "RETCODE_OUT_OF_RESOURCES";
    case ReturnCode_t::RETCODE_NOT_ENABLED: return "RETCODE_NOT_ENABLED";
    case ReturnCode_t::RETCODE_IMMUTABLE_POLICY: return "RETCODE_IMMUTABLE_POLICY";
    case ReturnCode_t::RETCODE_INCONSISTENT_POLICY: return "RETCODE_INCONSISTENT_POLICY";
    case ReturnCode_t::RETCODE_ALREADY_DELETED: return "RETCODE_ALREADY_DELETED";
    case ReturnCode_t::RETCODE_TIMEOUT: return "RETCODE_TIMEOUT";
    case ReturnCode_t::RETCODE_NO_DATA: return "RETCODE_NO_DATA";
    case ReturnCode_t::RETCODE_ILLEGAL_OPERATION: return "RETCODE_ILLEGAL_OPERATION";
    default: return "an unknown return code";
  }
}

}  // namespace

void DdsWriter::waitForAcknowledgments(double seconds) noexcept {
  if (writer == nullptr || !(seconds > 0.0)) return;
  try {
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(seconds));
  } catch (const std::exception&) {
    // A reader's process that died holding a shared-memory lock (see write()): nothing to wait for.
  }
}

bool DdsWriter::write(void* sample) noexcept {
  // Lockstep flow control: a KEEP_ALL writer never gets more than a quarter of its history ahead
  // of its slowest reliable reader (a recorder, an observer in another process). Fast DDS 2.9 as
  // Debian builds it fails a write on a full KEEP_ALL history instead of blocking, so the
  // framework waits for the acknowledgements itself. Lockstep is not real-time; realtime writers
  // never wait (ack_every = 0).
  //
  // Fast DDS 2.9 throws boost::interprocess::interprocess_exception ("Interprocess mutex timeout")
  // from write() when a reader's process died or was stopped inside a shared-memory or
  // data-sharing operation and holds its lock: that is a failed write (counted by the caller,
  // the process's supervision names the peer), never an escape from this noexcept function.
  //
  // The wait is short at first. A data-sharing reader acknowledges a sample when it takes it, and
  // only then: Fast DDS 2.9 answers no heartbeat of a data-sharing writer with an ACKNACK
  // (StatefulReader::send_acknack), so an acknowledgement lost on the way (a full shared-memory
  // port of a loaded machine) is repaired by the reader's next take alone. Waiting for every
  // acknowledgement right after the sample whose acknowledgement was lost would wait for ever,
  // with the readers waiting for the next sample (seen: a split lockstep deployment stopped for
  // 30 s at a flow-control point, its readers having run every cycle). So after kAckSlice without
  // them the writer goes on (its history holds three quarters more); only the third such wait in
  // a row, with the history then three quarters full, waits the full kAckBound and fails.
  bool ok = false;
  try {
    if (ack_every > 0 && writer != nullptr && ++since_ack >= ack_every) {
      since_ack = 0;
      const bool last_chance = unacked_waits + 1 >= kUnackedWaits;
      const ReturnCode_t rc = writer->wait_for_acknowledgments(last_chance ? kAckBound : kAckSlice);
      if (rc == ReturnCode_t::RETCODE_OK) {
        unacked_waits = 0;
      } else if (last_chance) {
        fail("the readers did not acknowledge within 30 s: wait_for_acknowledgments() returned ", returnCodeName(rc));
        return false;
      } else {
        ++unacked_waits;
      }
    }
    if (writer == nullptr) {
      fail("no DataWriter", "");
    } else {
      const ReturnCode_t rc = writer->write(sample, fdds::HANDLE_NIL);
      ok = rc == ReturnCode_t::RETCODE_OK;
      if (ok)
        failure_[0] = '\0';
      else
        fail("DataWriter::write() returned ", returnCodeName(rc));
    }
  } catch (const std::exception& e) {
    fail("Fast DDS threw: ", e.what());
  } catch (...) {
    fail("Fast DDS threw an exception", "");
  }
  // Readers on the same executor thread get the sample directly (see DdsEntities::connect).
  for (InputBase* in : local) {
    port->type().copy(PortAccess::nextSlot(*in), sample);
    PortAccess::commit(*in, realtimeNs());
  }
  return ok;
}

void DdsWriter::fail(const char* what, const char* detail) noexcept {
  std::snprintf(failure_, sizeof failure_, "%s%s", what, detail);
}

void Instance::setError(const std::string& e) {
  std::lock_guard<std::mutex> lock(error_mutex);
  error = e;
}

std::string Instance::lastError() const {
  std::lock_guard<std::mutex> lock(error_mutex);
  return error;
}

Instance* InstanceList::find(const std::string& name) const {
  for (const auto& in : list_)
    if (in->spec->name == name) return in.get();
  return nullptr;
}

std::string who(const ProcessContext& ctx, const Instance& in, const std::string& port) {
  std::string s = "process '" + ctx.process->name + "' component '" + in.spec->name + "'";
  if (!port.empty()) s += " port '" + port + "'";
  return s;
}

void enterError(Instance& in, const std::string& message) {
  in.setError(message);
  in.state.store(LifecycleState::kError);
  in.stats.state_since_cycle.store(in.stats.last_cycle.load(std::memory_order_relaxed), std::memory_order_relaxed);
  in.comp->onError();
}

bool activate(Instance& in, std::uint64_t cycle) {
  if (!hook(in, "onActivate", [&] { in.comp->onActivate(); })) return false;
  ComponentStats::bump(in.stats.activations);
  in.stats.state_since_cycle.store(cycle, std::memory_order_relaxed);
  in.stats.active_since_cycle.store(cycle, std::memory_order_relaxed);
  in.state.store(LifecycleState::kActive);
  return true;
}

bool deactivate(Instance& in, std::uint64_t cycle) {
  if (!hook(in, "onDeactivate", [&] { in.comp->onDeactivate(); })) return false;
  in.stats.state_since_cycle.store(cycle, std::memory_order_relaxed);
  in.state.store(LifecycleState::kInactive);
  return true;
}

std::unique_ptr<Instance> makeInstance(const ProcessContext& ctx, const ComponentSpec& spec) {
  auto in = std::make_unique<Instance>();
  in->spec = &spec;
  const ComponentRegistry::Entry* entry = ctx.registry.find(spec.type);
  if (entry == nullptr)
    throw RuntimeError(spec.where.str() + ": " + who(ctx, *in) + ": unknown component type '" + spec.type + "'");
  try {
    in->comp = entry->make();
  } catch (const std::exception& e) {
    throw RuntimeError(spec.where.str() + ": " + who(ctx, *in) + ": constructing type '" + spec.type +
                       "' failed: " + e.what());
  }
  ComponentContext& cc = ComponentAccess::context(*in->comp);
  cc.name = spec.name;
  cc.type = spec.type;
  cc.process = ctx.process->name;
  cc.time_mode = ctx.d.time_mode;
  cc.period = spec.trigger.kind == TriggerSpec::Kind::kPeriodic ? spec.trigger.period : 0.0;
  cc.base_dir = ctx.d.base_dir;
  cc.safety = ctx.d.safety;
  for (const ParamSetting& s : spec.params) {
    ParameterBase* p = in->comp->findParameter(s.name);
    std::string why;
    if (p == nullptr || !p->set(s.value, why))
      throw RuntimeError(s.where.str() + ": " + who(ctx, *in) + ": parameter '" + s.name +
                         "': " + (p ? why : std::string("unknown parameter")));
  }
  for (PortBase* p : in->comp->ports()) {
    if (p->direction() == PortDirection::kInput) {
      auto* input = static_cast<InputBase*>(p);
      PortAccess::allocate(*input);
      in->inputs.push_back(input);
    }
  }
  for (const PortBinding& b : spec.bindings) {
    PortBase* p = in->comp->findPort(b.port);
    if (p == nullptr || p->direction() != b.direction)
      throw RuntimeError(b.where.str() + ": " + who(ctx, *in, b.port) + ": no such " + toString(b.direction) + " port");
    PortAccess::bind(*p, b.topic);
  }
  if (spec.trigger.kind == TriggerSpec::Kind::kData) {
    for (const std::string& name : spec.trigger.inputs) {
      PortBase* p = in->comp->findPort(name);
      if (p == nullptr || p->direction() != PortDirection::kInput)
        throw RuntimeError(spec.trigger.where.str() + ": " + who(ctx, *in, name) + ": the trigger names no such input");
      in->trigger_inputs.push_back(static_cast<InputBase*>(p));
    }
    in->latest_only = ctx.d.time_mode == TimeMode::kRealtime;
    for (const InputBase* t : in->trigger_inputs) in->latest_only = in->latest_only && !t->options().lossless;
  }
  in->period_ns = static_cast<std::int64_t>(spec.trigger.period * 1e9 + 0.5);
  in->deadline_ns = static_cast<std::int64_t>(spec.trigger.deadline * 1e9 + 0.5);
  return in;
}

ComponentReport reportOf(const ProcessContext& ctx, const Instance& in) {
  ComponentReport r;
  r.name = in.spec->name;
  r.type = in.spec->type;
  r.process = ctx.process->name;
  r.state = in.state.load();
  if (in.end_state && r.state != LifecycleState::kError) r.state = *in.end_state;
  r.cycles = in.stats.cycles.load(std::memory_order_relaxed);
  r.exec_median = in.stats.exec_time.quantile(0.5) * 1e-9;
  r.exec_p99 = in.stats.exec_time.quantile(0.99) * 1e-9;
  r.exec_max = static_cast<double>(in.stats.exec_time.max()) * 1e-9;
  r.jitter_median = in.stats.jitter.quantile(0.5) * 1e-9;
  r.jitter_p99 = in.stats.jitter.quantile(0.99) * 1e-9;
  r.jitter_max = static_cast<double>(in.stats.jitter.max()) * 1e-9;
  r.deadline_misses = in.stats.deadline_misses.load(std::memory_order_relaxed);
  r.missed_cycles = in.stats.missed_cycles.load(std::memory_order_relaxed);
  r.update_errors = in.stats.update_errors.load(std::memory_order_relaxed);
  r.last_cycle = in.stats.last_cycle.load(std::memory_order_relaxed);
  r.activations = in.stats.activations.load(std::memory_order_relaxed);
  r.group = in.spec->group;
  r.state_since_cycle = in.stats.state_since_cycle.load(std::memory_order_relaxed);
  r.active_since_cycle = in.stats.active_since_cycle.load(std::memory_order_relaxed);
  if (in.comp) {
    for (const PortBase* p : in.comp->ports()) {
      if (p->direction() == PortDirection::kOutput) {
        const auto* o = static_cast<const OutputBase*>(p);
        r.writes += o->writes();
        r.write_failures += o->failures();
      } else {
        const auto* i = static_cast<const InputBase*>(p);
        r.samples_received += i->received();
        r.samples_overwritten += i->overwritten();
        r.foreign_samples += i->foreignSamples();
      }
    }
  }
  r.error = in.lastError();
  if (in.comp && !ctx.running.load()) r.counters = in.comp->counters();
  return r;
}

}  // namespace singularis::framework::rt
