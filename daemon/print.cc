#include "daemon/print.h"

#include <sstream>

namespace aex::daemon {

using namespace aex::blackboard;

namespace {

void PrintEntity(const State& s, EntityId id, int depth, std::ostringstream& out) {
  const Entity* e = s.entity(id);
  const std::string indent(2 * depth, ' ');
  out << indent << Name(e->kind) << " " << e->id << " '" << e->label << "'\n";
  for (const Descriptor* d : s.Descriptors(id)) {
    out << indent << "  " << d->name << " = " << ToJson(d->value) << "  [" << Name(d->status);
    if (d->uncertainty.confidence) out << ", confidence " << *d->uncertainty.confidence;
    out << "; " << d->provenance.knowledge_source << " via " << d->provenance.sensor << ", action "
        << d->provenance.action;
    if (d->supersedes) out << ", supersedes " << d->supersedes;
    out << "]\n";
  }
  for (EntityId child : s.Children(id)) PrintEntity(s, child, depth + 1, out);
}

}  // namespace

std::string DescribeBlackboard(const State& s) {
  std::ostringstream out;
  out << "blackboard: " << s.entity_count() << " entities, " << s.descriptor_count()
      << " descriptors, " << s.action_count() << " actions, " << s.event_count()
      << " events (last seq " << s.last_seq() << ")\n";
  for (EntityId ws : s.Children(0)) PrintEntity(s, ws, 0, out);
  if (s.action_count() > 0) out << "actions:\n";
  for (size_t i = 1; i <= s.action_count(); ++i) {
    const Action* a = s.action(static_cast<ActionId>(i));
    out << "  " << a->id << " " << a->knowledge_source << " (" << a->sensor << ")";
    if (a->target) out << " on entity " << a->target;
    out << ": " << Name(a->state);
    if (!a->reason.empty()) out << " (" << a->reason << ")";
    out << ", " << a->descriptor_count << " descriptors, " << s.ObservationsOf(a->id).size()
        << " observations\n";
  }
  return out.str();
}

}  // namespace aex::daemon
