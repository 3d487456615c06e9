#include "blackboard/pending.h"

#include <gtest/gtest.h>

namespace aex::blackboard {
namespace {

Pending Sample() {
  Pending p;
  Action a;
  a.id = 7;
  a.seq = 41;
  a.session = 2;
  a.knowledge_source = "range.view_faces";
  a.sensor = "range";
  a.target = 12;
  a.started_at = 1766195000.25;
  p.actions.push_back(a);
  Decision d;
  d.id = 5;
  d.seq = 42;
  d.session = 2;
  d.decided_at = 1766195000.5;
  d.chooser = "rules";
  d.knowledge_source = "range.view_faces";
  d.target = 12;
  d.action = 7;
  d.explanation_json = R"({"why":"a face \"unmeasured\"\nbelow"})";
  p.decisions.push_back(d);
  return p;
}

TEST(PendingTest, ARecordReadsBackAsWritten) {
  const Pending p = Sample();
  const std::optional<Pending> back = DecodePending(EncodePending(p));
  ASSERT_TRUE(back.has_value());
  ASSERT_EQ(back->actions.size(), 1u);
  ASSERT_EQ(back->decisions.size(), 1u);
  const Action& a = back->actions[0];
  EXPECT_EQ(a.id, 7);
  EXPECT_EQ(a.seq, 41);
  EXPECT_EQ(a.session, 2);
  EXPECT_EQ(a.knowledge_source, "range.view_faces");
  EXPECT_EQ(a.sensor, "range");
  EXPECT_EQ(a.target, 12);
  EXPECT_EQ(a.started_at, 1766195000.25);
  EXPECT_EQ(a.state, ActionState::kRunning);
  const Decision& d = back->decisions[0];
  EXPECT_EQ(d.id, 5);
  EXPECT_EQ(d.seq, 42);
  EXPECT_EQ(d.decided_at, 1766195000.5);
  EXPECT_EQ(d.chooser, "rules");
  EXPECT_EQ(d.action, 7);
  EXPECT_EQ(d.explanation_json, p.decisions[0].explanation_json);
  // Read from a file that held a longer record before: what follows this one is ignored.
  EXPECT_TRUE(DecodePending(EncodePending(p) + "tail of an older record").has_value());
}

// A crash in the middle of the write leaves a torn record; it must read as none, whatever the
// point it was torn at, and so must an older record partly written over.
TEST(PendingTest, ATornOrDamagedRecordReadsAsNone) {
  const std::string record = EncodePending(Sample());
  for (size_t cut = 0; cut < record.size(); ++cut) {
    EXPECT_FALSE(DecodePending(record.substr(0, cut)).has_value()) << "cut at " << cut;
  }
  for (size_t at = 0; at < record.size(); at += 7) {
    std::string damaged = record;
    damaged[at] = damaged[at] == '#' ? '$' : '#';
    EXPECT_FALSE(DecodePending(damaged).has_value()) << "byte " << at << " changed";
  }
  EXPECT_FALSE(DecodePending("").has_value());
  EXPECT_FALSE(DecodePending("\n").has_value());  // what a store writes when nothing is pending
  EXPECT_FALSE(DecodePending("aex-pending 1 2 0\n{}").has_value());
}

TEST(PendingTest, NothingPendingIsAnEmptyRecord) {
  const std::optional<Pending> back = DecodePending(EncodePending(Pending()));
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(back->empty());
}

}  // namespace
}  // namespace aex::blackboard
